#include "rsslam/eval/pchip.h"

#include <algorithm>
#include <cmath>

#include "rsslam/util/error.h"

namespace rsslam::eval {
namespace {

int Sign(double v) { return (v > 0) - (v < 0); }

// scipy's end-point rule (PchipInterpolator._edge_case).
double EdgeSlope(double h0, double h1, double m0, double m1) {
  double d = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1);
  if (Sign(d) != Sign(m0)) {
    d = 0.0;
  } else if (Sign(m0) != Sign(m1) && std::abs(d) > 3.0 * std::abs(m0)) {
    d = 3.0 * m0;
  }
  return d;
}

}  // namespace

std::vector<double> PchipSlopes(const std::vector<double>& x, const std::vector<double>& y) {
  const size_t n = x.size();
  RSSLAM_CHECK(n >= 2 && y.size() == n);
  std::vector<double> h(n - 1), m(n - 1);
  for (size_t k = 0; k + 1 < n; ++k) {
    h[k] = x[k + 1] - x[k];
    RSSLAM_CHECK_MSG(h[k] > 0, "PCHIP knots must increase strictly");
    m[k] = (y[k + 1] - y[k]) / h[k];
  }
  std::vector<double> d(n, 0.0);
  if (n == 2) {
    d[0] = d[1] = m[0];
    return d;
  }
  for (size_t k = 1; k + 1 < n; ++k) {
    const double m_prev = m[k - 1], m_next = m[k];
    if (Sign(m_prev) != Sign(m_next) || m_prev == 0.0 || m_next == 0.0) continue;  // d = 0
    const double w1 = 2.0 * h[k] + h[k - 1];
    const double w2 = h[k] + 2.0 * h[k - 1];
    d[k] = (w1 + w2) / (w1 / m_prev + w2 / m_next);
  }
  d[0] = EdgeSlope(h[0], h[1], m[0], m[1]);
  d[n - 1] = EdgeSlope(h[n - 2], h[n - 3], m[n - 2], m[n - 3]);
  return d;
}

Pchip::Pchip(std::vector<double> x, std::vector<double> y) : x_(std::move(x)), y_(std::move(y)) {
  d_ = PchipSlopes(x_, y_);
}

double Pchip::operator()(double xq) const {
  RSSLAM_CHECK_MSG(Covers(xq), "PCHIP does not extrapolate: " << xq);
  // Interval k with x_k <= xq <= x_{k+1}.
  size_t k = static_cast<size_t>(std::upper_bound(x_.begin(), x_.end(), xq) - x_.begin());
  k = std::min(k == 0 ? 0 : k - 1, x_.size() - 2);
  const double h = x_[k + 1] - x_[k];
  const double s = (xq - x_[k]) / h;
  const double s2 = s * s, s3 = s2 * s;
  // Cubic Hermite basis.
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s;
  const double h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  return h00 * y_[k] + h10 * h * d_[k] + h01 * y_[k + 1] + h11 * h * d_[k + 1];
}

}  // namespace rsslam::eval

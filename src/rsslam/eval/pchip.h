// Monotone piecewise cubic Hermite interpolation (PCHIP, Fritsch & Carlson 1980), exactly as
// scipy.interpolate.PchipInterpolator builds it, so resampled trajectories match what the
// thesis' evaluation (§3.2 "Interpolation", Fig. 3.1) and scipy users get:
//  - interior slopes: 0 where the neighbouring secants differ in sign or one is 0, else the
//    weighted harmonic mean  (w1 + w2) / (w1/m_{k-1} + w2/m_k),  w1 = 2h_k + h_{k-1},
//    w2 = h_k + 2h_{k-1};
//  - end slopes: the one-sided three-point estimate ((2h0 + h1) m0 − h0 m1) / (h0 + h1), set to 0
//    if its sign differs from m0's, and to 3 m0 if m0 and m1 differ in sign and |d| > 3|m0|;
//  - two points: the straight line.
// On monotone data the interpolant is monotone (no overshoot), which is why the thesis uses it.
#pragma once

#include <vector>

namespace rsslam::eval {

// Slopes d_k at the knots; x strictly increasing, x.size() == y.size() >= 2.
std::vector<double> PchipSlopes(const std::vector<double>& x, const std::vector<double>& y);

class Pchip {
 public:
  // x strictly increasing, at least two knots (internal check: callers validate input).
  Pchip(std::vector<double> x, std::vector<double> y);

  // Value at xq in [x.front(), x.back()]; no extrapolation (internal check).
  double operator()(double xq) const;
  bool Covers(double xq) const { return xq >= x_.front() && xq <= x_.back(); }

 private:
  std::vector<double> x_, y_, d_;
};

}  // namespace rsslam::eval

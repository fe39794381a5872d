// Window::MarginalizeOldest: the oldest frame and its points into the prior (window.h).
#include <Eigen/Cholesky>
#include <vector>

#include "rsslam/window/window.h"

namespace rsslam::window {

void Window::MarginalizeOldest(PriorGradient gradient) {
  if (size() < 2) return;
  constexpr int m = 0;
  SetMotionPriorWeights();
  // The frames m's points see, and m itself, take their first estimates now: from here on their
  // Jacobians are evaluated there, where the prior is linearised.
  std::vector<WindowPoint> hosted;
  for (const WindowPoint& p : points_) {
    if (p.host == m) hosted.push_back(p);
  }
  const std::vector<uint64_t> hosted_active =
      ActiveObservations(frames_, hosted, geometry_, options_);
  // m's motion prior and its successor's involve m and up to two frames after it.
  uint64_t touched = estimate_velocity_ ? uint64_t{7} << m : uint64_t{1} << m;
  for (const uint64_t a : hosted_active) touched |= a;
  for (int f = 0; f < size(); ++f) {
    if ((touched >> f) & 1u) FixFirstEstimate(&frames_[f]);
  }
  // The energy that involves m: its points' observations and depth priors, the prior so far,
  // and m's own frame priors (those of the other frames stay live).
  NormalEquations ne;
  ne.Reset(size(), Collected());
  PhotometricEnergy(frames_, hosted, hosted_active, geometry_, options_, &ne);
  FramePriorEnergy(&ne, m, /*with_prior=*/true);
  if (estimate_velocity_ && size() > m + 1) MotionPriorEnergy(m + 1, &ne);
  const Eigen::VectorXd d = Deltas();
  // At the first estimates: b(x_fej) = b(x) − H (x ⊟ x_fej) to first order.
  ne.b -= ne.H * d;
  Eigen::MatrixXd H;
  Eigen::VectorXd b;
  EliminatePoints(ne, 0.0, &H, &b);
  // Schur complement of m's free dimensions.
  std::vector<int> mi;
  for (int k = 0; k < kFrameDim; ++k) {
    if (Free(k)) mi.push_back(m * kFrameDim + k);
  }
  const int keep0 = (m + 1) * kFrameDim, nk = static_cast<int>(H.rows()) - keep0;
  Eigen::MatrixXd H_mm(mi.size(), mi.size()), H_km(nk, mi.size());
  Eigen::VectorXd b_m(mi.size());
  for (size_t r = 0; r < mi.size(); ++r) {
    b_m(r) = b(mi[r]);
    for (size_t c = 0; c < mi.size(); ++c) H_mm(r, c) = H(mi[r], mi[c]);
    H_km.col(r) = H.block(keep0, mi[r], nk, 1);
  }
  H_mm.diagonal().array() += 1e-9 * (1.0 + H_mm.diagonal().array().abs());
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(H_mm);
  prior_.H = H.bottomRightCorner(nk, nk) - H_km * ldlt.solve(H_km.transpose());
  prior_.b = b.tail(nk) - H_km * ldlt.solve(b_m);
  prior_.H = 0.5 * (prior_.H + prior_.H.transpose());
  if (gradient == PriorGradient::kDropped) prior_.b.setZero();
  prior_.active = true;
  RemoveFrame(m);
}

void Window::RemoveFrame(int index) {
  std::vector<WindowPoint> kept;
  for (WindowPoint& p : points_) {
    if (p.host == index) continue;
    if (p.host > index) --p.host;
    // Drop bit `index` of the mask; higher frames move down by one.
    const uint64_t low = p.target_mask & ((uint64_t{1} << index) - 1);
    p.target_mask = low | ((p.target_mask >> (index + 1)) << index);
    kept.push_back(p);
  }
  points_ = std::move(kept);
  frames_.erase(frames_.begin() + index);
  active_.clear();
  if (!frames_.empty() && !prior_.active) anchor_ = frames_.front().T_W_k;
}

}  // namespace rsslam::window

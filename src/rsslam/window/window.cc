#include "rsslam/window/window.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "rsslam/util/error.h"
#include "rsslam/window/projection.h"
#include "rsslam/window/select.h"

namespace rsslam::window {
namespace {

// The affine priors, in units of the photometric energy: a drift of the brightness gauge costs,
// a change the images show does not.
constexpr double kAffinePriorA = 1e3, kAffinePriorB = 1.0;

}  // namespace

Window::Window(const WindowOptions& options, const PinholeCamera& camera,
               const RollingShutterTiming& timing, bool estimate_velocity, bool estimate_affine)
    : options_(options), estimate_velocity_(estimate_velocity), estimate_affine_(estimate_affine) {
  options_.Check();
  geometry_.camera = camera;
  if (!timing.is_global_shutter()) geometry_.rows = RowTimeModel::From(timing, camera);
}

int Window::Find(int keyframe_id) const {
  for (int i = 0; i < size(); ++i) {
    if (frames_[i].id == keyframe_id) return i;
  }
  return -1;
}

void Window::AddFrame(int id, double t_s, const SE3& T_W_k, double scale, const ImageF& image,
                      const Vec6& velocity) {
  RSSLAM_CHECK(size() < 63);  // the points' target masks
  WindowFrame f;
  f.id = id;
  f.t_s = t_s;
  f.T_W_k = T_W_k;
  f.scale = scale;
  f.velocity = velocity;
  f.image = GradientImage(image);
  if (frames_.empty()) anchor_ = T_W_k;
  frames_.push_back(std::move(f));
  if (prior_.active) {  // the new frame is not in the prior: zero rows and columns
    const int n = size() * kFrameDim;
    prior_.H.conservativeResizeLike(Eigen::MatrixXd::Zero(n, n));
    prior_.b.conservativeResizeLike(Eigen::VectorXd::Zero(n));
  }
}

void Window::AddPoint(WindowPoint point) {
  RSSLAM_CHECK(point.host >= 0 && point.host < size());
  points_.push_back(point);
}

int Window::AddPoints(int host, const DepthMap& depth, int budget) {
  return AddPoints(host, SelectCandidates(frames_[host].image.image(), depth, budget, options_));
}

int Window::AddPoints(int host, const std::vector<Candidate>& candidates) {
  RSSLAM_CHECK(host >= 0 && host < size());
  for (const Candidate& c : candidates) points_.push_back(PointOf(frames_[host], host, c, options_));
  return static_cast<int>(candidates.size());
}

VecF Window::Delta(const WindowFrame& f) {
  VecF d = VecF::Zero();
  if (!f.fej) return d;
  d.segment<6>(kPoseDims) = (f.T_W_k_fej.Inverse() * f.T_W_k).Log();
  d.segment<6>(kVelocityDims) = f.velocity - f.velocity_fej;
  d(kAffineDims) = f.a - f.a_fej;
  d(kAffineDims + 1) = f.b - f.b_fej;
  return d;
}

Eigen::VectorXd Window::Deltas() const {
  Eigen::VectorXd d(size() * kFrameDim);
  for (int i = 0; i < size(); ++i) d.segment<kFrameDim>(i * kFrameDim) = Delta(frames_[i]);
  return d;
}

void Window::FixFirstEstimate(WindowFrame* f) {
  if (f->fej) return;
  f->fej = true;
  f->T_W_k_fej = f->T_W_k;
  f->velocity_fej = f->velocity;
  f->a_fej = f->a;
  f->b_fej = f->b;
}

bool Window::Free(int dim) const {
  if (dim < kVelocityDims) return true;
  if (dim < kAffineDims) return estimate_velocity_;
  return estimate_affine_;
}

FrameDims Window::Collected() const {
  if (estimate_velocity_) return estimate_affine_ ? FrameDims::kAll : FrameDims::kPoseVelocity;
  return estimate_affine_ ? FrameDims::kPoseAffine : FrameDims::kPose;
}

double Window::FramePriorEnergy(NormalEquations* ne, int only_frame, bool with_prior) const {
  double energy = 0;
  auto add = [&](int row, double residual, double weight) {
    energy += 0.5 * weight * residual * residual;
    if (ne) {
      ne->H(row, row) += weight;
      ne->b(row) += weight * residual;
    }
  };
  for (int i = 0; i < size(); ++i) {
    if (only_frame >= 0 && i != only_frame) continue;
    const WindowFrame& f = frames_[i];
    const int base = i * kFrameDim;
    if (!prior_.active && i == 0 && options_.gauge_prior_weight > 0) {  // until a prior holds it
      const Vec6 d = (anchor_.Inverse() * f.T_W_k).Log();
      for (int k = 0; k < 6; ++k) add(base + kPoseDims + k, d(k), options_.gauge_prior_weight);
    }
    if (estimate_affine_) {
      add(base + kAffineDims, f.a, kAffinePriorA);
      add(base + kAffineDims + 1, f.b, kAffinePriorB);
    }
    if (estimate_velocity_) energy += MotionPriorEnergy(i, ne);
  }
  if (prior_.active && with_prior) {
    const Eigen::VectorXd d = Deltas();
    energy += prior_.b.dot(d) + 0.5 * d.dot(prior_.H * d);
    if (ne) {
      ne->H += prior_.H;
      ne->b += prior_.b + prior_.H * d;
    }
  }
  return energy;
}

double Window::MotionPriorEnergy(int i, NormalEquations* ne) const {
  const int a = std::max(i - 1, 0), b = std::min(i + 1, size() - 1);
  if (a == b) return 0;
  const WindowFrame &fa = frames_[a], &fi = frames_[i], &fb = frames_[b];
  const double dt = fb.t_s - fa.t_s;
  if (!(dt > 0)) return 0;
  const SE3 T_i_a = fi.T_W_k.Inverse() * fa.T_W_k, T_i_b = fi.T_W_k.Inverse() * fb.T_W_k;
  const Vec6 r = fi.velocity - (T_i_b.Log() - T_i_a.Log()) / dt;
  Vec6 w;
  w << Vec3::Constant(motion_prior_v_), Vec3::Constant(motion_prior_w_);
  if (ne) {
    // ∂Log(T_i⁻¹ T_j)/∂ξ_j ≈ 1 and ∂/∂ξ_i ≈ −Ad(T_i_j⁻¹) (small relative motions).
    using M6 = Eigen::Matrix<double, 6, 6>;
    std::vector<std::pair<int, M6>> J;  // (frame dims offset, ∂r/∂ξ or ∂r/∂ν)
    J.emplace_back(i * kFrameDim + kVelocityDims, M6::Identity());
    if (b != i) J.emplace_back(b * kFrameDim, M6(-M6::Identity() / dt));
    if (a != i) J.emplace_back(a * kFrameDim, M6(M6::Identity() / dt));
    M6 J_i = M6::Zero();
    if (b != i) J_i += T_i_b.Inverse().Adjoint() / dt;
    if (a != i) J_i -= T_i_a.Inverse().Adjoint() / dt;
    J.emplace_back(i * kFrameDim, J_i);
    for (const auto& [ra, Ja] : J) {
      ne->b.segment<6>(ra) += Ja.transpose() * w.asDiagonal() * r;
      for (const auto& [rb, Jb] : J) {
        ne->H.block<6, 6>(ra, rb) += Ja.transpose() * w.asDiagonal() * Jb;
      }
    }
  }
  return 0.5 * r.dot(w.asDiagonal() * r);
}

double Window::TotalEnergy(NormalEquations* ne) const {
  if (ne) ne->Reset(size(), Collected());
  const double e = PhotometricEnergy(frames_, points_, active_, geometry_, options_, ne);
  return e + FramePriorEnergy(ne);
}

Eigen::VectorXd Window::SolveFrames(const NormalEquations& ne, double lambda) const {
  Eigen::MatrixXd H;
  Eigen::VectorXd b;
  EliminatePoints(ne, lambda, &H, &b);
  for (int i = 0; i < H.rows(); ++i) {
    if (!Free(i % kFrameDim)) {  // held: δ = 0
      H.row(i).setZero();
      H.col(i).setZero();
      H(i, i) = 1.0;
      b(i) = 0.0;
    } else {
      H(i, i) = H(i, i) * (1.0 + lambda) + 1e-9;
    }
  }
  return -H.ldlt().solve(b);
}

void Window::ApplyStep(const NormalEquations& ne, const Eigen::VectorXd& dx, double lambda) {
  for (int i = 0; i < size(); ++i) {
    WindowFrame& f = frames_[i];
    const VecF d = dx.segment<kFrameDim>(i * kFrameDim);
    f.T_W_k = f.T_W_k * SE3::Exp(d.segment<6>(kPoseDims));
    f.velocity += d.segment<6>(kVelocityDims);
    f.a += d(kAffineDims);
    f.b += d(kAffineDims + 1);
  }
  for (const PointBlock& pb : ne.points) {
    WindowPoint& p = points_[pb.point];
    const double step = PointStep(pb, dx, lambda);
    // Inverse depth stays positive: a step through zero halves it instead.
    p.idepth = p.idepth + step > 0 ? p.idepth + step : 0.5 * p.idepth;
  }
}

void Window::SetMotionPriorWeights() {
  std::vector<double> idepth;
  for (const WindowPoint& p : points_) idepth.push_back(p.idepth);
  double median_depth = 1.0;
  if (!idepth.empty()) {
    std::nth_element(idepth.begin(), idepth.begin() + idepth.size() / 2, idepth.end());
    median_depth = 1.0 / idepth[idepth.size() / 2];
  }
  const double s = options_.motion_prior_sigma_rad_s;
  motion_prior_w_ = 1.0 / (s * s);
  motion_prior_v_ = 1.0 / (s * s * median_depth * median_depth);
}

std::vector<Window::FrameState> Window::FrameStates() const {
  std::vector<FrameState> states;
  for (const WindowFrame& f : frames_) states.push_back({f.T_W_k, f.velocity, f.a, f.b});
  return states;
}

void Window::SetFrameStates(const std::vector<FrameState>& states) {
  for (int i = 0; i < size(); ++i) {
    frames_[i].T_W_k = states[i].T_W_k;
    frames_[i].velocity = states[i].velocity;
    frames_[i].a = states[i].a;
    frames_[i].b = states[i].b;
  }
}

OptimizeReport Window::Optimize() {
  OptimizeReport report;
  report.points = static_cast<int>(points_.size());
  if (size() < 2) return report;
  SetMotionPriorWeights();
  // TotalEnergy's first pass, choosing the active observations as it goes.
  NormalEquations ne;
  ne.Reset(size(), Collected());
  double energy = SelectAndLinearize(frames_, points_, geometry_, options_, &active_, &ne);
  energy += FramePriorEnergy(&ne);
  for (const uint64_t a : active_) report.active_observations += __builtin_popcountll(a);
  report.energy_before = energy;
  report.residuals = ne.residuals;
  double lambda = options_.lambda_initial;
  for (int it = 0; it < options_.max_iterations; ++it) {
    ++report.iterations;
    const std::vector<FrameState> frames_before = FrameStates();
    std::vector<double> idepth_before(points_.size());
    for (size_t i = 0; i < points_.size(); ++i) idepth_before[i] = points_[i].idepth;
    ApplyStep(ne, SolveFrames(ne, lambda), lambda);
    NormalEquations next;
    const double e = TotalEnergy(&next);
    if (e < energy) {
      const bool converged = energy - e < 1e-5 * energy;
      energy = e;
      ne = std::move(next);
      lambda = std::max(lambda * 0.5, 1e-7);
      if (converged) break;
    } else {
      SetFrameStates(frames_before);
      for (size_t i = 0; i < points_.size(); ++i) points_[i].idepth = idepth_before[i];
      lambda *= 10.0;
      if (lambda > 1e4) break;
    }
  }
  report.energy_after = energy;
  return report;
}

std::vector<Window::SeenPoint> Window::PointsSeenFrom(int i) const {
  const SE3 T_i_W = frames_[i].T_W_k.Inverse();
  std::vector<SeenPoint> seen;
  for (size_t k = 0; k < points_.size() && k < active_.size(); ++k) {
    const WindowPoint& p = points_[k];
    if (p.host == i || !((active_[k] >> i) & 1)) continue;
    const WindowFrame& h = frames_[p.host];
    const Vec3 q = T_i_W * HostRay(geometry_.camera, geometry_.rows, {h.T_W_k, h.velocity}, p.u,
                                   p.v, p.idepth, Derivatives::kNone)
                               .X;
    if (q.z() > 0) seen.push_back({geometry_.camera.Project(q), 1.0 / q.z()});
  }
  return seen;
}

Eigen::VectorXd Window::GaussNewtonStep() {
  SetMotionPriorWeights();
  active_ = ActiveObservations(frames_, points_, geometry_, options_);
  NormalEquations ne;
  TotalEnergy(&ne);
  return SolveFrames(ne, 0.0);
}

void Window::ForgetFirstEstimates() {
  for (WindowFrame& f : frames_) f.fej = false;
}

Eigen::MatrixXd Window::ReducedHessian() {
  NormalEquations ne;
  ne.Reset(size(), Collected());
  SelectAndLinearize(frames_, points_, geometry_, options_, &active_, &ne);
  if (prior_.active) ne.H += prior_.H;
  Eigen::MatrixXd H;
  Eigen::VectorXd b;
  EliminatePoints(ne, 0.0, &H, &b);
  return H;
}

std::vector<Mat6> Window::ConsecutiveInformation() {
  const Eigen::MatrixXd H = ReducedHessian();
  std::vector<int> free;
  for (int i = 0; i < H.rows(); ++i) {
    if (Free(i % kFrameDim)) free.push_back(i);
  }
  const int n = static_cast<int>(free.size());
  Eigen::MatrixXd Hf(n, n);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) Hf(r, c) = H(free[r], free[c]);
  }
  // A ridge for what no residual fixes (the absolute affine pair of a window without a prior).
  const double ridge = 1e-9 * std::max(1.0, Hf.diagonal().cwiseAbs().maxCoeff());
  Hf.diagonal().array() += ridge;
  const int per_frame = n / size();  // the pose first in every frame's free block
  std::vector<Mat6> information;
  for (int i = 0; i + 1 < size(); ++i) {
    Eigen::MatrixXd Hi = Hf;
    // Frame i held by a stiff prior: a fixed 10¹², of the order of the largest curvatures at
    // 640×480 (docs/window.md: making it relative to H is open).
    Hi.block(i * per_frame, i * per_frame, 6, 6).diagonal().array() += 1e12;
    // Only frame i+1's pose columns of the inverse.
    const int j = (i + 1) * per_frame;
    const Eigen::MatrixXd cov_j =
        Hi.ldlt().solve(Eigen::MatrixXd::Identity(n, n).middleCols(j, 6)).middleRows(j, 6);
    Mat6 info = cov_j.inverse();
    information.push_back(0.5 * (info + info.transpose()));
  }
  return information;
}

}  // namespace rsslam::window

#include "rsslam/sim/recorded_trajectory.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "rsslam/util/error.h"

namespace rsslam::sim {

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

std::string Seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3f s", s);
  return buf;
}

// Local linear least-squares fit y(τ) ≈ a + b τ of values y_j at offsets τ_j; returns a (the fit
// at τ = 0). With one sample, or samples at one time, the mean.
template <typename V>
V LocalLinearAtZero(const std::vector<double>& tau, const std::vector<V>& y) {
  const double n = static_cast<double>(tau.size());
  double mt = 0;
  V my = V::Zero();
  for (size_t j = 0; j < tau.size(); ++j) {
    mt += tau[j];
    my += y[j];
  }
  mt /= n;
  my /= n;
  double var = 0;
  V cov = V::Zero();
  for (size_t j = 0; j < tau.size(); ++j) {
    var += (tau[j] - mt) * (tau[j] - mt);
    cov += (tau[j] - mt) * (y[j] - my);
  }
  if (!(var > 1e-12 * n)) return my;
  return my - (cov / var) * mt;
}

// Pose at stamp t between the two samples around it (SLERP / linear); t within the samples.
SE3 Resample(const Trajectory& s, double t) {
  auto it = std::lower_bound(s.begin(), s.end(), t,
                             [](const StampedPose& p, double v) { return p.t < v; });
  if (it == s.begin()) return it->T_w_c;
  if (it == s.end()) return s.back().T_w_c;
  const StampedPose& a = *(it - 1);
  const StampedPose& b = *it;
  return InterpolateSlerpLinear(a.T_w_c, b.T_w_c, (t - a.t) / (b.t - a.t));
}

}  // namespace

void RecordedMotionOptions::Check() const {
  if (!(bin_rate_hz >= 5.0 && bin_rate_hz <= 1000.0))
    throw InputError("", 0, "recorded motion: bin rate must be in [5, 1000] Hz");
  if (!std::isfinite(start_s) || !std::isfinite(duration_s))
    throw InputError("", 0, "recorded motion: start and duration must be finite");
  if (duration_s == 0.0) throw InputError("", 0, "--duration: expected a time > 0 s");
}

RecordedMotion::RecordedMotion(const Trajectory& samples, const RecordedMotionOptions& options,
                               const std::string& source) {
  options.Check();
  if (samples.size() < 2) throw InputError(source, 0, "expected at least two poses to move along");
  const double dt = 1.0 / options.bin_rate_hz;
  first_stamp_s_ = samples.front().t;
  const double last = samples.back().t;
  // The first control pose sits one bin before the start and averages the half bin around it;
  // the last one two bins after the end.
  const double earliest = first_stamp_s_ + 1.5 * dt;
  start_stamp_s_ = options.start_s < 0 ? earliest : first_stamp_s_ + options.start_s;
  if (start_stamp_s_ < earliest - 1e-9) {
    throw InputError(source, 0,
                     "--start " + Seconds(options.start_s) +
                         ": the smoothing needs samples 1.5 bins before the start; the earliest "
                         "start is " +
                         Seconds(earliest - first_stamp_s_));
  }
  const double room = last - 2.5 * dt - start_stamp_s_;
  duration_s_ = options.duration_s < 0 ? room : options.duration_s;
  if (!(duration_s_ > 0) || duration_s_ > room + 1e-9) {
    throw InputError(source, 0,
                     "the stretch from " + Seconds(start_stamp_s_ - first_stamp_s_) + " for " +
                         Seconds(duration_s_) + " needs samples until " +
                         Seconds(start_stamp_s_ + duration_s_ + 2.5 * dt - first_stamp_s_) +
                         "; the recording ends at " + Seconds(last - first_stamp_s_));
  }
  knot_dt_s_ = dt;
  knot0_s_ = start_stamp_s_ - dt;
  const int n = static_cast<int>(std::floor(duration_s_ / dt + 1e-9)) + 4;
  size_t j = 0;
  std::vector<double> tau;
  std::vector<Vec3> pos, rot;
  for (int i = 0; i < n; ++i) {
    const double c = knot0_s_ + i * dt, lo = c - 0.5 * dt, hi = c + 0.5 * dt;
    while (j < samples.size() && samples[j].t < lo) ++j;
    size_t end = j;
    while (end < samples.size() && samples[end].t < hi) ++end;
    if (end == j) {
      const double before = j > 0 ? samples[j - 1].t : first_stamp_s_;
      const double after = j < samples.size() ? samples[j].t : last;
      throw InputError(source, 0,
                       "the stretch contains a gap: no sample from " +
                           Seconds(before - first_stamp_s_) + " to " +
                           Seconds(after - first_stamp_s_) + " (" + Seconds(after - before) +
                           ", longer than a bin of " + Seconds(dt) + ")");
    }
    const SO3 R_ref = samples[(j + end - 1) / 2].T_w_c.so3();
    tau.clear();
    pos.clear();
    rot.clear();
    for (size_t k = j; k < end; ++k) {
      tau.push_back(samples[k].t - c);
      pos.push_back(samples[k].T_w_c.translation());
      rot.push_back((R_ref.Inverse() * samples[k].T_w_c.so3()).Log());
    }
    p_.push_back(LocalLinearAtZero(tau, pos));
    R_.push_back(R_ref * SO3::Exp(LocalLinearAtZero(tau, rot)));
  }
  for (int i = 0; i + 1 < n; ++i) d_.push_back((R_[i].Inverse() * R_[i + 1]).Log());
  Place();
}

SE3 RecordedMotion::Spline(double t_rec_s) const {
  const int n = static_cast<int>(p_.size());
  const double s = (t_rec_s - knot0_s_) / knot_dt_s_;
  const int i = std::clamp(static_cast<int>(std::floor(s)), 1, n - 3);
  const double u = s - i, u2 = u * u, u3 = u2 * u;
  // Cumulative uniform cubic B-spline basis (the B̃_1..B̃_3 of Kim et al.).
  const double b1 = (5.0 + 3.0 * u - 3.0 * u2 + u3) / 6.0;
  const double b2 = (1.0 + 3.0 * u + 3.0 * u2 - 2.0 * u3) / 6.0;
  const double b3 = u3 / 6.0;
  const Vec3 p = p_[i - 1] + b1 * (p_[i] - p_[i - 1]) + b2 * (p_[i + 1] - p_[i]) +
                 b3 * (p_[i + 2] - p_[i + 1]);
  const SO3 R =
      R_[i - 1] * SO3::Exp(b1 * d_[i - 1]) * SO3::Exp(b2 * d_[i]) * SO3::Exp(b3 * d_[i + 1]);
  return SE3(R, p);
}

SE3 RecordedMotion::T_rec_c(double t_rec_s) const { return Spline(t_rec_s); }

SE3 RecordedMotion::T_w_c(double t_s) const {
  const SE3 T = Spline(start_stamp_s_ + t_s);
  return SE3(placement_.R * T.so3(),
             placement_.scale * (placement_.R * T.translation()) + placement_.t);
}

void RecordedMotion::PathBounds(Vec3* min_w, Vec3* max_w) const {
  *min_w = path_min_w_;
  *max_w = path_max_w_;
}

void RecordedMotion::Place() {
  // Mean camera down (y) and viewing (z) axes over the stretch, in the recording's world.
  Vec3 down = Vec3::Zero(), ahead = Vec3::Zero();
  for (size_t i = 1; i + 2 < R_.size(); ++i) {
    const Mat3 R = R_[i].matrix();
    down += R.col(1);
    ahead += R.col(2);
  }
  down.normalize();
  ahead -= ahead.dot(down) * down;
  if (ahead.norm() < 1e-3 * static_cast<double>(R_.size())) {
    // The camera turned all the way round: any horizontal direction will do.
    ahead = down.unitOrthogonal();
  }
  ahead.normalize();
  Mat3 R_s_rec;
  R_s_rec.row(0) = down.cross(ahead).transpose();
  R_s_rec.row(1) = down.transpose();
  R_s_rec.row(2) = ahead.transpose();
  placement_.R = SO3(R_s_rec);
  placement_.t = Vec3::Zero();
  // Centre the path's bounding box (sampled at 100 Hz and at the end) on the origin.
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  const int steps = static_cast<int>(std::ceil(duration_s_ * 100.0));
  for (int k = 0; k <= steps; ++k) {
    const Vec3 p = T_w_c(std::min(duration_s_, k / 100.0)).translation();
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  placement_.t = -0.5 * (lo + hi);
  path_min_w_ = lo + placement_.t;
  path_max_w_ = hi + placement_.t;
}

RateStats RawAngularRate(const Trajectory& samples, double t0_s, double t1_s, double rate_hz) {
  std::vector<double> rates;
  if (rate_hz <= 0) {
    for (size_t i = 0; i + 1 < samples.size(); ++i) {
      const StampedPose &a = samples[i], &b = samples[i + 1];
      if (a.t < t0_s || b.t > t1_s || !(b.t > a.t)) continue;
      rates.push_back((a.T_w_c.so3().Inverse() * b.T_w_c.so3()).Log().norm() / (b.t - a.t) / kDeg);
    }
  } else {
    const double step = 1.0 / rate_hz;
    SE3 prev = Resample(samples, t0_s);
    for (int k = 1; t0_s + k * step <= t1_s + 1e-12; ++k) {
      const SE3 cur = Resample(samples, t0_s + k * step);
      rates.push_back((prev.so3().Inverse() * cur.so3()).Log().norm() / step / kDeg);
      prev = cur;
    }
  }
  return StatsOf(std::move(rates));
}

}  // namespace rsslam::sim

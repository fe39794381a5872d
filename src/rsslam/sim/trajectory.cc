#include "rsslam/sim/trajectory.h"

#include <algorithm>
#include <cmath>

#include "rsslam/sim/random.h"
#include "rsslam/sim/scene.h"
#include "rsslam/util/error.h"

namespace rsslam::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

struct Wave {
  double amplitude, omega, phase;  // amplitude · sin(omega t + phase)
};
// Smooth step amplitude · Φ((t − t0) / sigma) (Φ the normal CDF): a rotation burst whose rate is
// a Gaussian pulse peaking at amplitude / (sigma √(2π)).
struct Step {
  double t0, sigma, amplitude;
};
// Gaussian bump amplitude · exp(−½((t − t0) / sigma)²): an out-and-back nod during a burst.
struct Bump {
  double t0, sigma, amplitude;
};

struct Channel {
  double offset = 0.0;
  double rate = 0.0;  // linear drift per second (the loop's steady turn)
  std::vector<Wave> waves;
  std::vector<Step> steps;
  std::vector<Bump> bumps;

  double At(double t) const {
    double v = offset + rate * t;
    for (const Wave& w : waves) v += w.amplitude * std::sin(w.omega * t + w.phase);
    for (const Step& s : steps)
      v += s.amplitude * 0.5 * std::erfc(-(t - s.t0) / (s.sigma * 1.4142135623730951));
    for (const Bump& b : bumps) {
      const double z = (t - b.t0) / b.sigma;
      v += b.amplitude * std::exp(-0.5 * z * z);
    }
    return v;
  }
  void ScaleTime(double factor) {
    rate *= factor;
    for (Wave& w : waves) w.omega *= factor;
  }
};

// Waves with amplitudes summing to `amplitude_sum` (so the channel never exceeds it) and
// frequencies in [omega_lo, omega_hi] rad/s.
void AddWaves(int count, double amplitude_sum, double omega_lo, double omega_hi, Rng* rng,
              Channel* c) {
  std::vector<double> weights(count);
  double total = 0.0;
  for (double& w : weights) total += (w = rng->Uniform(0.4, 1.0));
  for (double w : weights) {
    c->waves.push_back({amplitude_sum * w / total, rng->Uniform(omega_lo, omega_hi),
                        rng->Uniform(0.0, 2.0 * kPi)});
  }
}

}  // namespace

struct ContinuousTrajectory::Impl {
  Vec3 center = Vec3::Zero();
  Channel position[3];
  Channel yaw, pitch, roll;
  double time_scale = 1.0;  // the speed scale: T(t) = path(time_scale · t)
  double duration = 0.0;
  std::shared_ptr<const PoseCurve> curve;  // if set, the pose comes from it instead

  SE3 At(double t_s) const {
    if (curve) return curve->T_w_c(t_s);
    const double t = time_scale * t_s;
    const Vec3 p = center + Vec3(position[0].At(t), position[1].At(t), position[2].At(t));
    const Eigen::Quaterniond q = Eigen::AngleAxisd(yaw.At(t), Vec3::UnitY()) *
                                 Eigen::AngleAxisd(pitch.At(t), Vec3::UnitX()) *
                                 Eigen::AngleAxisd(roll.At(t), Vec3::UnitZ());
    return SE3(SO3(q), p);
  }
};

ContinuousTrajectory ContinuousTrajectory::FromCurve(std::shared_ptr<const PoseCurve> curve) {
  RSSLAM_CHECK(curve != nullptr);
  auto impl = std::make_shared<Impl>();
  impl->duration = curve->duration_s();
  impl->curve = std::move(curve);
  ContinuousTrajectory t;
  t.impl = std::move(impl);
  return t;
}

SE3 ContinuousTrajectory::T_w_c(double t_s) const {
  RSSLAM_CHECK(impl != nullptr);
  return impl->At(t_s);
}

double ContinuousTrajectory::duration_s() const { return impl ? impl->duration : 0.0; }

Trajectory ContinuousTrajectory::Sample(double rate_hz) const {
  RSSLAM_CHECK(rate_hz > 0);
  Trajectory out;
  const long n = static_cast<long>(std::floor(duration_s() * rate_hz + 1e-9));
  out.reserve(n + 1);
  for (long i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / rate_hz;
    out.push_back({t, T_w_c(t)});
  }
  return out;
}

void MotionOptions::Check() const {
  if (!(speed_scale > 0.0 && speed_scale <= 10.0))
    throw InputError("", 0, "speed scale must be in (0, 10]");
  if (!(duration_s > 0.0 && duration_s <= 36000.0))
    throw InputError("", 0, "trajectory duration must be in (0, 36000] s");
}

MotionStats MeasureMotion(const ContinuousTrajectory& trajectory, double step_s) {
  RSSLAM_CHECK(step_s > 0);
  MotionStats s;
  const double h = 0.5 * step_s;
  const double d = trajectory.duration_s();
  long n = 0;
  for (double t = h; t + h <= d; t += step_s, ++n) {
    const SE3 a = trajectory.T_w_c(t - h), b = trajectory.T_w_c(t + h);
    const double v = (b.translation() - a.translation()).norm() / step_s;
    const double w = (a.so3().Inverse() * b.so3()).Log().norm() / step_s / kDeg;
    s.mean_linear_mps += v;
    s.mean_angular_dps += w;
    s.max_linear_mps = std::max(s.max_linear_mps, v);
    s.max_angular_dps = std::max(s.max_angular_dps, w);
  }
  if (n > 0) {
    s.mean_linear_mps /= n;
    s.mean_angular_dps /= n;
  }
  return s;
}

RateStats StatsOf(std::vector<double> rates) {
  RateStats s;
  s.count = static_cast<int>(rates.size());
  if (rates.empty()) return s;
  for (double r : rates) s.mean += r;
  s.mean /= static_cast<double>(rates.size());
  // The nearest-rank 95th percentile.
  const size_t k = static_cast<size_t>(std::ceil(0.95 * static_cast<double>(rates.size()))) - 1;
  std::nth_element(rates.begin(), rates.begin() + k, rates.end());
  s.p95 = rates[k];
  s.max = *std::max_element(rates.begin() + k, rates.end());
  return s;
}

RateStats MeasureAngularRate(const ContinuousTrajectory& trajectory, double step_s) {
  RSSLAM_CHECK(step_s > 0);
  std::vector<double> rates;
  const double h = 0.5 * step_s;
  for (double t = h; t + h <= trajectory.duration_s(); t += step_s) {
    const SO3 a = trajectory.T_w_c(t - h).so3(), b = trajectory.T_w_c(t + h).so3();
    rates.push_back((a.Inverse() * b).Log().norm() / step_s / kDeg);
  }
  return StatsOf(std::move(rates));
}

namespace {

// Mean speeds of a path over a long window at time scale 1 (to calibrate the presets).
MotionStats CalibrationStats(const ContinuousTrajectory::Impl& impl) {
  auto probe = std::make_shared<ContinuousTrajectory::Impl>(impl);
  probe->duration = 60.0;
  probe->time_scale = 1.0;
  ContinuousTrajectory t;
  t.impl = probe;
  return MeasureMotion(t, 0.01);
}

struct PresetSpeeds {
  double linear_mps, angular_dps;
};

// What a hand does on top of a smooth drift (recorded hand-held motion): turns of 10–30° about
// the vertical at 45–80°/s peak every 1.5–4 s, often with a nod or a tilt, and 2–4 Hz wobble of
// under a degree (the jerk of a hand, which mocap keeps after low-pass filtering at hand
// bandwidth).
void AddHandheldTurns(double horizon_s, Rng* rng, ContinuousTrajectory::Impl* impl) {
  for (double t0 = rng->Uniform(0.5, 2.0); t0 < horizon_s; t0 += rng->Uniform(1.5, 4.0)) {
    const double angle = rng->Uniform(10, 30) * kDeg * rng->Sign();
    const double peak = rng->Uniform(45, 80) * kDeg;
    const double sigma = std::abs(angle) / (peak * std::sqrt(2 * kPi));
    impl->yaw.steps.push_back({t0, sigma, angle});
    if (rng->Uniform() < 0.6)
      impl->pitch.bumps.push_back({t0, 1.5 * sigma, rng->Uniform(-5, 5) * kDeg});
    if (rng->Uniform() < 0.3)
      impl->roll.bumps.push_back({t0, 1.5 * sigma, rng->Uniform(-4, 4) * kDeg});
  }
  for (Channel* c : {&impl->yaw, &impl->pitch, &impl->roll}) {
    for (int i = 0; i < 2; ++i) {
      c->waves.push_back(
          {rng->Uniform(0.2, 0.6) * kDeg, 2 * kPi * rng->Uniform(2, 4), rng->Uniform(0, 2 * kPi)});
    }
  }
}

// Whole laps of an ellipse, all terms harmonics of the lap frequency: exactly periodic. The
// nominal lap takes 20 s / speed_scale; the lap is stretched or shrunk (by at most 1.5× / 2×)
// so that a whole number of laps ends at `duration`. Sequences shorter than half a lap keep
// the nominal lap (sane speeds) and do not return.
void MakeLoop(const MotionOptions& options, const Vec3& half, Rng* rng_ptr,
              ContinuousTrajectory::Impl* impl) {
  Rng& rng = *rng_ptr;
  const double nominal_lap_s = 20.0 / options.speed_scale;
  const double laps = std::round(options.duration_s / nominal_lap_s);
  const double w = laps >= 1.0 ? 2.0 * kPi * laps / options.duration_s : 2.0 * kPi / nominal_lap_s;
  impl->position[0].waves.push_back({0.95 * half.x(), w, kPi / 2});  // x = r cos φ
  impl->position[2].waves.push_back({0.95 * half.z(), w, 0.0});      // z = r sin φ
  impl->position[1].waves.push_back({0.5 * half.y(), 2 * w, rng.Uniform(0, 2 * kPi)});
  impl->position[1].waves.push_back({0.4 * half.y(), 3 * w, rng.Uniform(0, 2 * kPi)});
  // Looking outwards (forward (sin ψ, cos ψ) ≈ (cos φ, sin φ)) and a little ahead.
  impl->yaw.offset = kPi / 2 + 0.4;
  impl->yaw.rate = -w;
  impl->yaw.waves.push_back({8 * kDeg, 2 * w, rng.Uniform(0, 2 * kPi)});
  impl->yaw.waves.push_back({5 * kDeg, 3 * w, rng.Uniform(0, 2 * kPi)});
  impl->pitch.waves.push_back({8 * kDeg, 2 * w, rng.Uniform(0, 2 * kPi)});
  impl->pitch.waves.push_back({5 * kDeg, 5 * w, rng.Uniform(0, 2 * kPi)});
  impl->roll.waves.push_back({3 * kDeg, 3 * w, rng.Uniform(0, 2 * kPi)});
}

// The mean speeds each random preset is calibrated to.
PresetSpeeds TargetSpeeds(MotionPreset preset) {
  PresetSpeeds target{0.3, 30.0};
  switch (preset) {
    case MotionPreset::kSlow:
      target = {0.3, 30.0};
      break;
    case MotionPreset::kMedium:
      target = {0.6, 60.0};
      break;
    case MotionPreset::kFast:
      target = {1.0, 35.0};
      break;
    case MotionPreset::kShake:
      target = {0.2, 15.0};
      break;
    case MotionPreset::kHandheld:
      target = {0.27, 17.0};  // the base; the turns below add the rest of the rotation
      break;
    case MotionPreset::kLoop:
      break;
  }
  return target;
}

// A smooth random path bounded by the free region (amplitudes sum below its half size).
void AddSmoothPath(const Vec3& half, Rng* rng, ContinuousTrajectory::Impl* impl) {
  for (int a = 0; a < 3; ++a) AddWaves(4, 0.96 * half[a], 0.4, 1.6, rng, &impl->position[a]);
  AddWaves(3, 90 * kDeg, 0.4, 1.6, rng, &impl->yaw);
  impl->yaw.offset = rng->Uniform(-kPi, kPi);
  AddWaves(3, 17 * kDeg, 0.4, 1.6, rng, &impl->pitch);
  impl->pitch.offset = rng->Uniform(-6, 6) * kDeg;
  AddWaves(2, 6 * kDeg, 0.4, 1.6, rng, &impl->roll);
}

// Calibrate the frequencies to the preset's mean speeds (the speed is linear in the time scale;
// translation and rotation are scaled separately).
void CalibrateSpeeds(const PresetSpeeds& target, ContinuousTrajectory::Impl* impl) {
  const MotionStats s = CalibrationStats(*impl);
  const double k_lin = target.linear_mps / s.mean_linear_mps;
  for (Channel& c : impl->position) c.ScaleTime(k_lin);
  const double k_rot = target.angular_dps / s.mean_angular_dps;
  impl->yaw.ScaleTime(k_rot);
  impl->pitch.ScaleTime(k_rot);
  impl->roll.ScaleTime(k_rot);
}

// Rotation bursts: a quick turn of 35–70° about the vertical with a nod, every 1.5–3 s.
void AddRotationBursts(double horizon_s, Rng* rng, ContinuousTrajectory::Impl* impl) {
  for (double t0 = rng->Uniform(0.6, 1.5); t0 < horizon_s; t0 += rng->Uniform(1.5, 3.0)) {
    const double angle = rng->Uniform(35, 70) * kDeg * rng->Sign();
    const double peak = rng->Uniform(100, 150) * kDeg;
    const double sigma = std::abs(angle) / (peak * std::sqrt(2 * kPi));
    impl->yaw.steps.push_back({t0, sigma, angle});
    impl->pitch.bumps.push_back({t0, sigma, rng->Uniform(-6, 6) * kDeg});
  }
}

// Hand shake: 5–12 Hz, a few tenths of a degree per axis and about a millimetre.
void AddHandShake(Rng* rng_ptr, ContinuousTrajectory::Impl* impl) {
  Rng& rng = *rng_ptr;
  for (Channel* c : {&impl->yaw, &impl->pitch, &impl->roll}) {
    for (int i = 0; i < 3; ++i) {
      c->waves.push_back(
          {rng.Uniform(0.15, 0.35) * kDeg, 2 * kPi * rng.Uniform(5, 12), rng.Uniform(0, 2 * kPi)});
    }
  }
  for (Channel& c : impl->position) {
    for (int i = 0; i < 2; ++i) {
      c.waves.push_back(
          {rng.Uniform(0.4, 1.2) * 1e-3, 2 * kPi * rng.Uniform(4, 9), rng.Uniform(0, 2 * kPi)});
    }
  }
}

}  // namespace

ContinuousTrajectory MakeTrajectory(const MotionOptions& options, const Scene& scene) {
  options.Check();
  const SceneBounds& bounds = scene.Bounds();
  const Vec3 center = 0.5 * (bounds.free_min_w + bounds.free_max_w);
  const Vec3 half = 0.5 * (bounds.free_max_w - bounds.free_min_w);
  auto impl = std::make_shared<ContinuousTrajectory::Impl>();
  impl->center = center;
  impl->duration = options.duration_s;
  Rng rng(HashWords(options.seed, 0x77a7, static_cast<uint64_t>(options.preset)));

  if (options.preset == MotionPreset::kLoop) {
    MakeLoop(options, half, &rng, impl.get());
    ContinuousTrajectory t;
    t.impl = impl;
    return t;
  }

  const PresetSpeeds target = TargetSpeeds(options.preset);
  AddSmoothPath(half, &rng, impl.get());
  CalibrateSpeeds(target, impl.get());
  const double horizon = options.duration_s * options.speed_scale + 5.0;
  if (options.preset == MotionPreset::kFast) AddRotationBursts(horizon, &rng, impl.get());
  if (options.preset == MotionPreset::kHandheld) AddHandheldTurns(horizon, &rng, impl.get());
  if (options.preset == MotionPreset::kShake) AddHandShake(&rng, impl.get());
  impl->time_scale = options.speed_scale;
  ContinuousTrajectory t;
  t.impl = impl;
  return t;
}

}  // namespace rsslam::sim

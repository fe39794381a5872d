// Continuous hand-held-like camera trajectories T_w_c(t) inside a Scene's free region.
//
// Every coordinate is a finite sum of sinusoids plus smooth error-function steps (rotation
// bursts), so T_w_c(t) is C^∞ in t: velocity and acceleration are continuous everywhere, as the
// rolling-shutter model (constant velocity over a readout) and tests of it need. Orientation is
// R_w_c = R_y(yaw) R_x(pitch) R_z(roll) with the world's y axis pointing down (scene.h): yaw turns
// about the vertical, pitch nods, roll about the optical axis; |pitch| ≤ ~25°, |roll| ≤ ~8°, so
// the camera always looks at walls, boxes or panels (0.9–5.5 m away), never through a wall.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "rsslam/geometry/se3.h"
#include "rsslam/geometry/trajectory.h"

namespace rsslam::sim {

class Scene;

enum class MotionPreset {
  kSlow,      // ≈0.3 m/s, ≈30°/s
  kMedium,    // ≈0.6 m/s, ≈60°/s
  kFast,      // ≈1 m/s, ≈70°/s with rotation bursts peaking at 120–200°/s every 1.5–3 s
  kShake,     // slow path (≈0.2 m/s) with 5–12 Hz hand shake of a few tenths of a degree
  kLoop,      // laps (~20 s) of an ellipse looking outwards; T_w_c(duration) == T_w_c(0) for
              // durations of at least 10 s / speed_scale
  kHandheld,  // like recorded hand-held motion (TUM fr1_xyz, fr2_desk, fr3_teddy): ≈0.27 m/s,
              // a smooth drift plus turns of 10–30° peaking at 45–80°/s every 1.5–4 s, so the
              // angular rate comes in bursts (p95 about twice the mean)
};

struct MotionOptions {
  MotionPreset preset = MotionPreset::kSlow;
  double speed_scale = 1.0;  // multiplies linear and angular speeds (a time warp of the path)
  uint64_t seed = 0;
  double duration_s = 10.0;
  void Check() const;  // throws InputError
};

// A smooth pose curve other than the presets' (e.g. a recorded motion, recorded_trajectory.h).
class PoseCurve {
 public:
  virtual ~PoseCurve() = default;
  virtual SE3 T_w_c(double t_s) const = 0;  // t_s in [0, duration_s()]
  virtual double duration_s() const = 0;
};

// Smooth (C² or better) camera-to-world trajectory, queryable at any time in [0, duration].
class ContinuousTrajectory {
 public:
  static ContinuousTrajectory FromCurve(std::shared_ptr<const PoseCurve> curve);
  SE3 T_w_c(double t_s) const;
  double duration_s() const;
  // Poses sampled every 1 / rate_hz seconds over [0, duration] (e.g. the 1 kHz ground truth).
  Trajectory Sample(double rate_hz) const;
  struct Impl;
  std::shared_ptr<const Impl> impl;
};

ContinuousTrajectory MakeTrajectory(const MotionOptions& options, const Scene& scene);

// Speeds measured from a trajectory by finite differences (what a preset actually does).
struct MotionStats {
  double mean_linear_mps = 0, max_linear_mps = 0;
  double mean_angular_dps = 0, max_angular_dps = 0;
};
MotionStats MeasureMotion(const ContinuousTrajectory& trajectory, double step_s = 1e-3);

// Mean, 95th percentile and maximum of a rate (e.g. the angular rate in °/s).
struct RateStats {
  double mean = 0, p95 = 0, max = 0;
  int count = 0;
};
RateStats StatsOf(std::vector<double> rates);
// The angular rate |ω| in °/s of a trajectory, by central differences every step_s.
RateStats MeasureAngularRate(const ContinuousTrajectory& trajectory, double step_s = 1e-3);

}  // namespace rsslam::sim

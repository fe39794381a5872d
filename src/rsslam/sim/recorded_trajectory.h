// Recorded camera motion (motion capture at 100–300 Hz, TUM / EuRoC ground truth) as a smooth
// trajectory to render twins along, placed in a room built around it.
//
// 1. Gaps: the recording is cut into bins of 1 / bin_rate_hz seconds; a bin without a sample is a
//    gap (markers lost), and a stretch that needs one is refused, naming its time.
// 2. Low-pass to hand bandwidth: each bin gives one control pose, the local linear least-squares
//    fit of its samples evaluated at the bin's centre (positions, and rotations in the tangent
//    space of the bin's middle sample): the bin average, unbiased by where the samples fall.
//    Averaging into 30 Hz bins removes the sub-millimetre jitter that differentiating raw 100 Hz
//    samples turns into angular-rate spikes, and keeps what a 30 Hz camera sees of a hand.
// 3. Interpolation: a uniform cubic B-spline through the control poses, positions in R³ and
//    rotations as a cumulative B-spline on SO(3) (Kim, Kim & Shin 1995; Lovegrove et al. 2013):
//    C² in both, so the rows of a rolling-shutter frame have continuous velocity. It invents no
//    motion: a position is a convex combination (weights ≥ 0, summing to 1) of four consecutive
//    control points, so the curve stays in their convex hull and cannot overshoot; a rotation
//    moves along the geodesics between consecutive control rotations by fractions in [0, 1].
//    (Translation and rotation are splined apart rather than on SE(3), so the position keeps the
//    convex-hull property instead of following screw motions.)
// 4. Placement: one rigid similarity (scale 1, metres kept) maps the recording's world into the
//    scene's (y down): the mean camera down axis becomes +y, the mean viewing direction +z, and
//    the centre of the path's bounding box the origin. PathBounds() is what the room must hold.
#pragma once

#include <string>
#include <vector>

#include "rsslam/geometry/se3.h"
#include "rsslam/geometry/trajectory.h"
#include "rsslam/sim/trajectory.h"

namespace rsslam::sim {

struct RecordedMotionOptions {
  // Start of the stretch in seconds after the recording's first sample; < 0: as early as the
  // smoothing allows (it needs 1.5 bins of samples before the start).
  double start_s = -1.0;
  double duration_s = -1.0;   // < 0: until the recording ends (less 2.5 bins)
  double bin_rate_hz = 30.0;  // control poses per second (the low-pass)
  void Check() const;         // throws InputError
};

// p_scene = scale · R · p_recording + t; R_scene_c = R · R_recording_c.
struct Similarity {
  double scale = 1.0;
  SO3 R;
  Vec3 t = Vec3::Zero();
};

class RecordedMotion : public PoseCurve {
 public:
  // `samples`: camera-to-world poses of the recording in time order (as io/trajectory_io reads
  // them); `source` names the recording in errors. Throws InputError for a stretch outside the
  // recording or containing a gap.
  RecordedMotion(const Trajectory& samples, const RecordedMotionOptions& options,
                 const std::string& source);

  SE3 T_w_c(double t_s) const override;  // scene frame, t_s in [0, duration]
  double duration_s() const override { return duration_s_; }
  // The smoothed recording in its own world at recording time t_rec_s.
  SE3 T_rec_c(double t_rec_s) const;

  double start_stamp_s() const { return start_stamp_s_; }  // recording stamp of t_s = 0
  double start_offset_s() const { return start_stamp_s_ - first_stamp_s_; }
  const Similarity& placement() const { return placement_; }
  // Axis-aligned box (scene frame) holding the camera's whole path.
  void PathBounds(Vec3* min_w, Vec3* max_w) const;

 private:
  SE3 Spline(double t_rec_s) const;
  void Place();

  double first_stamp_s_ = 0, start_stamp_s_ = 0, duration_s_ = 0;
  double knot0_s_ = 0, knot_dt_s_ = 0;  // control pose i sits at knot0 + i · knot_dt
  std::vector<Vec3> p_;                 // control positions (recording frame)
  std::vector<SO3> R_;                  // control rotations
  std::vector<Vec3> d_;                 // Log(R_i⁻¹ R_{i+1})
  Similarity placement_;
  Vec3 path_min_w_ = Vec3::Zero(), path_max_w_ = Vec3::Zero();
};

// Angular rate |ω| in °/s of the raw samples over recording stamps [t0, t1]: by differences of
// consecutive samples when rate_hz <= 0, else of the recording resampled every 1 / rate_hz s
// (SLERP between the neighbouring samples).
RateStats RawAngularRate(const Trajectory& samples, double t0_s, double t1_s, double rate_hz);

}  // namespace rsslam::sim

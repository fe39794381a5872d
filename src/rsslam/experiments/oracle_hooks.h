// The oracle experiments (`rsslam lab oracle`): on a simulator dataset, the truth in one place
// of the loop at a time, through the system's one seam (system/experiment_hooks.h), to measure
// which estimate limits a rolling-shutter mode end to end (docs/experiments.md has the results).
#pragma once

#include <functional>
#include <optional>
#include <vector>

#include "rsslam/experiments/truth.h"
#include "rsslam/system/experiment_hooks.h"
#include "rsslam/system/options.h"

namespace rsslam::experiments {

// The simulator's truth as functions of a frame's first-row time (sim_truth.h).
struct SimulatorTruth {
  std::function<ImageF(double)> z_at;            // global-shutter z-depth, metres (0: none)
  std::function<ImageF(double)> gs_image_at;     // the global-shutter image
  std::function<SE3(double)> T_w_c_at;           // camera-to-world motion, metres
};

struct OracleOptions {
  // New keyframes' inverse depth := the true one in the keyframe's scale (TrueDepthScale), at
  // the pixels with an estimate; and again after every depth update; only for keyframes made up
  // to depth_until_s.
  bool keyframe_depth = false;
  bool depth_after_updates = false;
  double depth_until_s = 1e300;
  // When > 0, the true depth only around about this many well-spread estimates of each new
  // keyframe (SpreadPointsMask): what depth refined at a window's points could give at best.
  int depth_points = 0;
  // With depth_points: every estimate corrected by the truth at those points, interpolated
  // (CorrectTowardsTrueDepth), instead of the truth around them only.
  bool depth_points_correct_all = false;
  bool keyframe_image = false;   // new keyframes' image := the global-shutter one
  bool keyframe_motion = false;  // aware: new keyframes rectified with the true row poses
  bool velocity = false;         // aware: the velocity held at the true one over the readout
  // Rectify modes: frames rectified with the true motion (plane at plane_depth_m, or each grid
  // node's true depth with known_depth; each row's own pose with every_row).
  bool known_motion = false;
  double plane_depth_m = 2.0;
  bool known_depth = false;
  bool every_row = false;
};

// One keyframe's depth error against the truth, when made and when replaced.
struct DepthRecord {
  int keyframe_id = 0;
  double t_s = 0;
  bool final = false;
  TrueDepthError error;
};

class OracleHooks : public system::ExperimentHooks {
 public:
  // `options` must outlive the hooks (camera, timing, rectifier and mode of the run).
  OracleHooks(const system::SystemOptions& options, SimulatorTruth truth, OracleOptions oracle);

  void OnKeyframeDepth(int id, double t_s, system::DepthEvent event, DepthMap* depth) override;
  void OnKeyframeImage(double t_s, const ImageF& raw, ImageF* image) override;
  std::optional<ImageF> Rectify(double t_s, const ImageF& raw) override;
  std::optional<Vec6> HeldVelocity(double t_s, int keyframe_id, double keyframe_t_s,
                                   const DepthMap& keyframe_depth) override;

  const std::vector<DepthRecord>& records() const { return records_; }

 private:
  const ImageF& TrueZ(int keyframe_id, double keyframe_t_s);  // cached for the newest asked
  ImageF RectifyWithTruth(double t_s, const ImageF& raw, bool every_row, bool translation,
                          double plane_depth_m) const;

  const system::SystemOptions& options_;
  SimulatorTruth truth_;
  OracleOptions oracle_;
  int z_keyframe_ = -1;
  ImageF z_;
  std::vector<DepthRecord> records_;
};

}  // namespace rsslam::experiments

// What the system tells the outside world as it runs (LSD-SLAM's Output3DWrapper idea without a
// GUI): every frame's outcome as it is computed, and keyframes when they are made or change.
// Observers are called from the thread that produced the result; they must not block for long.
#pragma once

#include <cstdint>
#include <string>

#include "rsslam/geometry/se3.h"
#include "rsslam/geometry/sim3.h"

namespace rsslam::system {

enum class FrameState { kTracked, kLost, kRelocalised, kInitialised };
const char* ToString(FrameState state);

struct FrameResult {
  int64_t index = 0;  // input frame index
  double t_s = 0.0;   // first-row time
  FrameState state = FrameState::kLost;
  SE3 T_w_c;                  // meaningful unless state == kLost
  int keyframe_id = -1;       // keyframe tracked against
  bool new_keyframe = false;  // this frame became a keyframe
  double good_fraction = 0.0;
  double final_cost = 0.0;
  double residual_to_contrast = 0.0;  // SE3TrackingResult::residual_to_contrast
  // Aware mode: the tracked velocity (v, ω) in the first-row camera per second, v in the
  // keyframe's units (RsTrackingResult::velocity); zero otherwise.
  Vec6 velocity = Vec6::Zero();
  std::string loss_reason;  // why it was lost (empty otherwise)
  bool tracked() const { return state != FrameState::kLost; }
};

class Observer {
 public:
  virtual ~Observer() = default;
  virtual void OnFrame(const FrameResult& /*result*/) {}
  virtual void OnKeyframe(int /*id*/, double /*t_s*/, const Sim3& /*S_w_kf*/) {}
};

}  // namespace rsslam::system

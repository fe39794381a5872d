// Two-pass bootstrap. Monocular LSD-SLAM starts from a random depth that converges over the first
// frames, and the poses tracked meanwhile carry the scale of a depth that is still changing (on
// real sequences those frames hold most of the error: docs/experiments.md). A probe run over the first frames converges the depth; that depth, carried
// back into the first frame (System::DepthInFirstKeyframe), is where the run proper then starts
// (System::SetInitialDepth), so the first frames are tracked against a converged map. The probe
// is the run's only source of randomness (its random initial depth), as before.
//
// The caller keeps the probe's frames and feeds them again to the run's System: the probe writes
// nothing and its System is discarded.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>

#include "rsslam/image/image.h"
#include "rsslam/system/options.h"
#include "rsslam/system/system.h"

namespace rsslam::system {

class BootstrapProbe {
 public:
  // The probe runs `options` synchronously (RunnerOptions are ignored) and without observers.
  explicit BootstrapProbe(const SystemOptions& options);

  // Feeds the next frame. Returns false once the probe has what it needs (after
  // BootstrapOptions::replay_frames frames, or when it has made one keyframe more than
  // replay_max_keyframes, so that the last of those has had its refinement): later frames are not
  // wanted.
  bool Feed(int64_t index, double t_s, const ImageF& image);
  int frames() const { return frames_; }

  // The depth for the run's first keyframe, or nullopt (the probe re-initialised, or saw no
  // frame): the run then starts from the random depth as without replay.
  std::optional<System::CarriedDepth> Result() const;

 private:
  BootstrapOptions options_;
  std::unique_ptr<System> probe_;
  int frames_ = 0;
  bool done_ = false;
};

}  // namespace rsslam::system

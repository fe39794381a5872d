#include "rsslam/system/bootstrap_replay.h"

namespace rsslam::system {

namespace {

SystemOptions ProbeOptions(SystemOptions options) {
  options.runner.mode = RunnerMode::kSynchronous;
  return options;
}

}  // namespace

BootstrapProbe::BootstrapProbe(const SystemOptions& options)
    : options_(options.bootstrap), probe_(std::make_unique<System>(ProbeOptions(options))) {}

bool BootstrapProbe::Feed(int64_t index, double t_s, const ImageF& image) {
  if (done_) return false;
  probe_->Feed(index, t_s, image);
  ++frames_;
  done_ = frames_ >= options_.replay_frames || probe_->stats().keyframes > options_.replay_max_keyframes;
  return !done_;
}

std::optional<System::CarriedDepth> BootstrapProbe::Result() const {
  if (frames_ == 0) return std::nullopt;
  return probe_->DepthInFirstKeyframe(options_.replay_min_coverage);
}

}  // namespace rsslam::system

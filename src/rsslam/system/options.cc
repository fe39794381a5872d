#include "rsslam/system/options.h"

#include "rsslam/system/observer.h"
#include "rsslam/util/error.h"

namespace rsslam::system {
namespace {

template <class E>
E ParseEnum(const std::string& s, EnumNames<E> names, const char* what) {
  E value{};
  if (!EnumFromName(s, names, &value)) {
    throw InputError("", 0,
                     std::string(what) + ": expected " + EnumChoices(names) + ", found '" + s + "'");
  }
  return value;
}

}  // namespace

EnumNames<RollingShutterMode> RollingShutterModeNames() {
  static const EnumNames<RollingShutterMode>::Entry names[] = {
      {"off", RollingShutterMode::kOff},
      {"rectify-rotation", RollingShutterMode::kRectifyRotation},
      {"rectify", RollingShutterMode::kRectify},
      {"aware", RollingShutterMode::kAware}};
  return names;
}
const char* ToString(RollingShutterMode mode) { return EnumName(mode, RollingShutterModeNames()); }
RollingShutterMode ParseRollingShutterMode(const std::string& s) {
  return ParseEnum(s, RollingShutterModeNames(), "--rolling-shutter");
}

EnumNames<RsMotionSource> RsMotionSourceNames() {
  static const EnumNames<RsMotionSource>::Entry names[] = {
      {"velocity", RsMotionSource::kVelocity}, {"keyframe", RsMotionSource::kKeyframe}};
  return names;
}

EnumNames<Backend> BackendNames() {
  static const EnumNames<Backend>::Entry names[] = {{"filter", Backend::kFilter},
                                                     {"window", Backend::kWindow}};
  return names;
}

EnumNames<RunnerMode> RunnerModeNames() {
  static const EnumNames<RunnerMode>::Entry names[] = {{"sync", RunnerMode::kSynchronous},
                                                        {"threaded", RunnerMode::kThreaded}};
  return names;
}
const char* ToString(RunnerMode mode) { return EnumName(mode, RunnerModeNames()); }
RunnerMode ParseRunnerMode(const std::string& s) {
  return ParseEnum(s, RunnerModeNames(), "--runner");
}

void RollingShutterOptions::Check() const { CheckOptionRanges(*this, "rolling_shutter."); }

void TrackingOptions::Check() const {
  reference.Check();
  tracker.Check();
  recovery.Check();
  CheckOptionRanges(*this, "tracking.");
  if (tracker.schedule.coarsest_level >= reference.num_levels) {
    throw InputError("", 0,
                     "option tracking.tracker.schedule.coarsest_level: expected below "
                     "tracking.reference.num_levels");
  }
}

void LoopOptions::Check() const {
  constraints.Check();
  CheckOptionRanges(*this, "loop.");
}

void MapOptions::Check() const {
  CheckOptionRanges(*this, "map.");
  // The newest keyframes stay whole: tracking may still be building a view of the one before the
  // newest when the graph stage compacts.
  if (full_keyframes == 0 || full_keyframes == 1) {
    throw InputError("", 0,
                     "map.full_keyframes: expected -1 or at least 2, found " +
                         std::to_string(full_keyframes));
  }
}

void SystemOptions::Check() const {
  const std::string cam = camera.Problem();
  if (!cam.empty()) throw InputError("", 0, "camera: " + cam);
  const std::string rs = timing.Problem();
  if (!rs.empty()) throw InputError("", 0, "rolling shutter timing: " + rs);
  tracking.Check();
  depth.Check();
  rolling_shutter.Check();
  loop.Check();
  map.Check();
  window.Check();
  CheckOptionRanges(*this);
  const int levels = tracking.reference.num_levels;
  if ((camera.width >> (levels - 1)) < 8 || (camera.height >> (levels - 1)) < 8)
    throw InputError("", 0, "image too small for the pyramid (coarsest level below 8 px)");
}

depth::KeyframeSelectionOptions SystemOptions::KeyframeSelection() const {
  depth::KeyframeSelectionOptions k = keyframes;
  const bool window = backend == Backend::kWindow;
  if (k.threshold == 0) k.threshold = window ? 0.25f : 1.0f;
  // The filter stays LSD-SLAM's (no residual rule): 0 is kept, and means none.
  if (k.cost_factor == 0 && window) k.cost_factor = 3.0f;
  return k;
}

const char* ToString(FrameState state) {
  switch (state) {
    case FrameState::kTracked:
      return "tracked";
    case FrameState::kLost:
      return "lost";
    case FrameState::kRelocalised:
      return "relocalised";
    case FrameState::kInitialised:
      return "initialised";
  }
  return "?";
}

}  // namespace rsslam::system

#include "rsslam/window/options.h"

namespace rsslam::window {

void WindowOptions::Check() const { CheckOptionRanges(*this, "window."); }

}  // namespace rsslam::window

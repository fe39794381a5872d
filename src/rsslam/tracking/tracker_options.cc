#include "rsslam/tracking/tracker_options.h"

#include <string>

namespace rsslam {

void LmSchedule::Check() const {
  CheckOptionRanges(*this, "schedule.");
  if (coarsest_level < finest_level) {
    throw InputError("", 0,
                     "option schedule: expected finest_level <= coarsest_level, found " +
                         std::to_string(finest_level) + " > " + std::to_string(coarsest_level));
  }
}

}  // namespace rsslam

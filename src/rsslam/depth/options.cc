#include "rsslam/depth/options.h"

#include <cmath>
#include <string>

#include "rsslam/util/error.h"

namespace rsslam::depth {
namespace {
void Require(bool ok, const std::string& what) {
  if (!ok) throw InputError("", 0, "depth options: " + what);
}
}  // namespace

void StereoOptions::Check() const {
  CheckOptionRanges(*this, "stereo.");
  Require(max_search_px >= min_search_px, "stereo: need min_search_px <= max_search_px");
  Require(max_magnification > min_magnification,
          "stereo: need min_magnification < max_magnification");
}

void FusionOptions::Check() const {
  CheckOptionRanges(*this, "fusion.");
  Require(validity_initial <= validity_max, "fusion: need validity_initial <= validity_max");
}

void RegularizeOptions::Check() const { CheckOptionRanges(*this, "regularize."); }

void PropagateOptions::Check() const { CheckOptionRanges(*this, "propagate."); }

void InitOptions::Check() const {
  CheckOptionRanges(*this, "init.");
  Require(random_max > random_min, "init: need random_min < random_max");
}

void DepthOptions::Check() const {
  stereo.Check();
  fusion.Check();
  regularize.Check();
  propagate.Check();
  init.Check();
  CheckOptionRanges(*this, "depth.");
  Require(init.initial_validity <= fusion.validity_max,
          "init.initial_validity must be <= fusion.validity_max");
}

void KeyframeSelectionOptions::Check() const { CheckOptionRanges(*this, "keyframes."); }

}  // namespace rsslam::depth

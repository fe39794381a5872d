// A self-contained SVG figure of one or more comparisons: on the left the trajectories from
// above (the reference in black, each aligned estimate in its colour, on the two axes along which
// the reference extends most), on the right the translation error over time (or frame index).
#pragma once

#include <string>
#include <vector>

#include "rsslam/eval/evaluate.h"

namespace rsslam::eval {

// All results must share one reference. InputError if the file cannot be written.
void WriteComparisonSvg(const std::string& path, const std::vector<EvalResult>& results,
                        const std::string& key_label = "time [s]");

}  // namespace rsslam::eval

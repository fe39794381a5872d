// Summary statistics of per-pose errors, as evo_ape and the TUM scripts print them (numpy's
// definitions: population std, median = mean of the two middle values for an even count).
#pragma once

#include <cstddef>
#include <vector>

namespace rsslam::eval {

struct ErrorStats {
  size_t n = 0;
  double rmse = 0, mean = 0, median = 0, std = 0, min = 0, max = 0, sse = 0;
};

// All fields NaN (n = 0) for an empty list.
ErrorStats ComputeErrorStats(std::vector<double> errors);

}  // namespace rsslam::eval

#include "rsslam/eval/stability.h"

#include <cmath>
#include <string>

#include "rsslam/util/error.h"

namespace rsslam::eval {

StabilityStats ComputeStability(const std::vector<int>& runs_per_success,
                                int runs_after_last_success) {
  if (runs_after_last_success < 0) {
    throw InputError("", 0, "expected a non-negative count of trailing failed runs");
  }
  StabilityStats s;
  s.runs_per_success = runs_per_success;
  s.successes = static_cast<int>(runs_per_success.size());
  s.runs_after_last_success = runs_after_last_success;
  s.runs = runs_after_last_success;
  for (int r : runs_per_success) {
    if (r < 1) {
      throw InputError("", 0,
                       "expected r_i >= 1 runs per success (the successful run counts), "
                       "found " +
                           std::to_string(r));
    }
    s.runs += r;
  }
  if (s.successes == 0) return s;
  const double n = s.successes;
  double sum = 0.0;
  for (int r : runs_per_success) sum += r;
  const double mean = sum / n;  // eq. 3.6
  double var = 0.0;
  for (int r : runs_per_success) var += (r - mean) * (r - mean);
  s.mean_runs = mean;
  s.std_runs = std::sqrt(var / n);  // eq. 3.7
  return s;
}

StabilityStats StabilityFromOutcomes(const std::vector<bool>& run_succeeded) {
  std::vector<int> r;
  int since_last = 0;
  for (bool ok : run_succeeded) {
    ++since_last;
    if (ok) {
      r.push_back(since_last);
      since_last = 0;
    }
  }
  return ComputeStability(r, since_last);
}

}  // namespace rsslam::eval

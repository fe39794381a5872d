// Tracking stability, thesis §3.2 "Tracking stability", eqs. 3.6–3.7: runs are repeated until N
// runs without tracking loss ("successes") are collected; r_i is the number of runs made for the
// i-th success, counting that successful run (so r_i ≥ 1, and r_i = 1 means it succeeded at once);
//   μ_runs = (1/N) Σ r_i,   σ_runs = √((1/N) Σ (r_i − μ_runs)²)   (population form, as printed).
// Zero successes is a valid outcome: N = 0, μ and σ are undefined (absent), and the runs made
// are still reported.
#pragma once

#include <optional>
#include <vector>

namespace rsslam::eval {

struct StabilityStats {
  int successes = 0;                  // N
  int runs = 0;                       // all runs made
  int runs_after_last_success = 0;    // failed runs not followed by a success
  std::vector<int> runs_per_success;  // r_i
  std::optional<double> mean_runs;    // μ_runs, eq. 3.6
  std::optional<double> std_runs;     // σ_runs, eq. 3.7
};

// From r_i directly (each ≥ 1, else InputError); `runs_after_last_success` failures may follow.
StabilityStats ComputeStability(const std::vector<int>& runs_per_success,
                                int runs_after_last_success = 0);

// From the outcome of every run in order (true = no tracking loss).
StabilityStats StabilityFromOutcomes(const std::vector<bool>& run_succeeded);

}  // namespace rsslam::eval

// Running one planned job here as a child process and measuring what it used, so that a plan can
// ask a batch system for the CPUs, memory and time its tasks need (plan_launchers.h).
#pragma once

#include <string>
#include <vector>

namespace rsslam::app {

struct MeasuredJob {
  int exit_code = -1;  // −1: killed by a signal or could not start
  double wall_s = 0.0;
  double cpu_s = 0.0;        // user + system time of the job (all its threads)
  double peak_rss_mb = 0.0;  // the job's largest resident set (getrusage's ru_maxrss)
};

// Runs argv[0] with `argv` (no shell), standard output and error into `log_path`, and waits.
MeasuredJob RunMeasuredJob(const std::vector<std::string>& argv, const std::string& log_path);

}  // namespace rsslam::app

// The launchers of a plan (stability_plan.h): a GNU parallel script and a Slurm job-array
// script, both running the lines of the plan's jobs.txt, with the resources a task needs taken
// from measured runs.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "job_measure.h"

namespace rsslam::app {

// What one task (one run) asks the batch system for.
struct TaskResources {
  int cpus = 1;
  int mem_mb = 256;
  int time_min = 30;
};

// From measured runs: CPUs from the busiest one's CPU time over wall time, memory with a margin
// over the largest peak RSS, time with a margin over the longest (another seed may reinitialise
// or keep more keyframes).
TaskResources ResourcesFromMeasurements(const std::vector<MeasuredJob>& measured);
nlohmann::json ResourcesJson(const TaskResources& r);
TaskResources ResourcesFromJson(const nlohmann::json& j);  // InputError on a malformed block

// Writes <dir>/run-parallel.sh and <dir>/run-slurm.sbatch for `jobs` lines of <dir>/jobs.txt
// (`dir` absolute). Slurm runs at most `throttle` tasks at once.
void WriteLaunchers(const std::string& dir, int jobs, const TaskResources& r,
                    const std::string& job_name, int throttle);

}  // namespace rsslam::app

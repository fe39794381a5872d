#include "plan_launchers.h"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "rsslam/util/error.h"

namespace rsslam::app {
namespace {

// Margins over the measured run: other seeds of the same setup differ in keyframes and
// reinitialisations, other setups of a sweep in their mode.
constexpr double kMemoryFactor = 1.25;
constexpr int kMemoryExtraMb = 64;
constexpr double kTimeFactor = 4.0;
constexpr int kTimeExtraMin = 5;

void WriteScript(const std::string& path, const std::string& text) {
  {
    std::ofstream out(path);
    out << text;
    if (!out) throw InputError(path, 0, "cannot write the launcher");
  }
  ::chmod(path.c_str(), 0755);
}

std::string ParallelScript(const std::string& dir, const TaskResources& r) {
  const int percent = std::max(1, 100 / r.cpus);
  return "#!/usr/bin/env bash\n"
         "# Runs this plan with GNU parallel, one line of jobs.txt per job. A run was measured "
         "to use\n# " +
         std::to_string(r.cpus) + " CPU" + (r.cpus == 1 ? "" : "s") +
         ", so by default one runs per " +
         (r.cpus == 1 ? "core" : std::to_string(r.cpus) + " cores") + " (--jobs " +
         std::to_string(percent) +
         "%).\n"
         "# Arguments go to parallel:\n"
         "#   bash run-parallel.sh                            this machine\n"
         "#   bash run-parallel.sh --jobs 4                   4 runs at once\n"
         "#   bash run-parallel.sh --sshloginfile hosts.txt   the machines listed there; they "
         "must see\n"
         "#     this folder, the rsslam binary and the datasets at the same paths (a shared "
         "file system)\n"
         "# Running it again runs only what is missing: a job whose result exists ends at once.\n"
         "set -euo pipefail\n"
         "plan='" +
         dir +
         "'\n"
         "mkdir -p \"$plan/logs\"\n"
         "exec parallel --jobs " +
         std::to_string(percent) +
         "% --joblog \"$plan/logs/parallel-joblog.txt\" \"$@\" < \"$plan/jobs.txt\"\n";
}

std::string SlurmScript(const std::string& dir, int jobs, const TaskResources& r,
                        const std::string& name, int throttle) {
  return "#!/usr/bin/env bash\n"
         "# Runs this plan as a Slurm job array, one task per line of jobs.txt:\n"
         "#   sbatch run-slurm.sbatch\n"
         "# Submitting again runs only what is missing (a job whose result exists ends at once);\n"
         "# one line K of jobs.txt alone:  sbatch --array=$((K - 1)) run-slurm.sbatch\n"
         "# CPUs, memory and time per task come from the run(s) measured by the plan "
         "(plan.json,\n"
         "# \"resources\"); options given to sbatch override these lines (--partition, "
         "--account, ...).\n"
         "#SBATCH --job-name=" +
         name +
         "\n"
         "#SBATCH --array=0-" +
         std::to_string(jobs - 1) + "%" + std::to_string(throttle) +
         "\n"
         "#SBATCH --ntasks=1\n"
         "#SBATCH --cpus-per-task=" +
         std::to_string(r.cpus) +
         "\n"
         "#SBATCH --mem=" +
         std::to_string(r.mem_mb) +
         "M\n"
         "#SBATCH --time=" +
         std::to_string(r.time_min) +
         "\n"
         "#SBATCH --output=" +
         dir +
         "/logs/slurm-%A_%a.out\n"
         "set -euo pipefail\n"
         "line=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" '" +
         dir +
         "/jobs.txt')\n"
         "if [[ -z $line ]]; then\n"
         "  echo \"run-slurm: no line $((SLURM_ARRAY_TASK_ID + 1)) in " +
         dir +
         "/jobs.txt\" >&2\n"
         "  exit 2\n"
         "fi\n"
         "exec bash -c \"$line\"\n";
}

}  // namespace

TaskResources ResourcesFromMeasurements(const std::vector<MeasuredJob>& measured) {
  TaskResources r;
  double cpus = 1.0, rss_mb = 0.0, wall_s = 0.0;
  for (const MeasuredJob& m : measured) {
    // A tenth of a core of slack: process start and output writing are not worth a CPU more.
    if (m.wall_s > 0) cpus = std::max(cpus, m.cpu_s / m.wall_s - 0.1);
    rss_mb = std::max(rss_mb, m.peak_rss_mb);
    wall_s = std::max(wall_s, m.wall_s);
  }
  r.cpus = std::max(1, static_cast<int>(std::ceil(cpus)));
  const double mem_mb = kMemoryFactor * rss_mb + kMemoryExtraMb;
  r.mem_mb = 64 * static_cast<int>(std::ceil(mem_mb / 64.0));
  r.time_min = static_cast<int>(std::ceil(kTimeFactor * wall_s / 60.0)) + kTimeExtraMin;
  return r;
}

nlohmann::json ResourcesJson(const TaskResources& r) {
  return {{"cpus_per_task", r.cpus}, {"mem_mb", r.mem_mb}, {"time_min", r.time_min}};
}

TaskResources ResourcesFromJson(const nlohmann::json& j) {
  TaskResources r;
  try {
    r.cpus = j.at("cpus_per_task").get<int>();
    r.mem_mb = j.at("mem_mb").get<int>();
    r.time_min = j.at("time_min").get<int>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError("plan.json", 0, std::string("resources: ") + e.what());
  }
  return r;
}

void WriteLaunchers(const std::string& dir, int jobs, const TaskResources& r,
                    const std::string& job_name, int throttle) {
  RSSLAM_CHECK(jobs >= 1 && throttle >= 1);
  WriteScript(dir + "/run-parallel.sh", ParallelScript(dir, r));
  WriteScript(dir + "/run-slurm.sbatch", SlurmScript(dir, jobs, r, job_name, throttle));
}

}  // namespace rsslam::app

#include "stability_plan.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "job_measure.h"
#include "option_table.h"
#include "plan_launchers.h"
#include "rsslam/util/error.h"

namespace rsslam::app {
namespace {

namespace fs = std::filesystem;

constexpr int kSlurmThrottle = 32;  // tasks of the array at once (--array=0-N%32)

std::string Absolute(const std::string& path) {
  return path.empty() ? path : fs::absolute(path).lexically_normal().string();
}

// A word for `bash -c`: as is when it has only safe characters, else single-quoted.
std::string ShellWord(const std::string& s) {
  const bool safe = !s.empty() && s.find_first_not_of(
                                      "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOP"
                                      "QRSTUVWXYZ0123456789_-./,:=+@%") == std::string::npos;
  if (safe) return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string ShellLine(const std::vector<std::string>& argv) {
  std::string line;
  for (const std::string& a : argv) line += (line.empty() ? "" : " ") + ShellWord(a);
  return line;
}

// The binary that plans is the one that runs: jobs name it by its absolute path.
std::string SelfPath() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw InputError("/proc/self/exe", 0, "cannot find the rsslam binary: " + ec.message());
  return self.string();
}

// One run: `rsslam stability --job SEED` with the setup's config file, in its folder.
std::vector<std::string> JobArgs(const std::string& rsslam, const fs::path& setup_dir,
                                 const PlannedSetup& s, const StabilityOptions& o, uint64_t seed) {
  std::vector<std::string> a = {rsslam, "stability", "--config",
                                (setup_dir / "config.json").string()};
  if (!s.gt.empty()) a.insert(a.end(), {"--gt", s.gt});
  a.insert(a.end(), {"--out", setup_dir.string(), "--successes", std::to_string(o.successes),
                     "--max-runs", std::to_string(o.max_runs), "--first-seed",
                     std::to_string(o.first_seed), "--job", std::to_string(seed)});
  return a;
}

// plan.json without what may change when the same plan is written again.
nlohmann::json PlanIdentity(const Plan& plan) {
  nlohmann::json setups = nlohmann::json::array();
  for (const PlannedSetup& s : plan.setups) {
    setups.push_back({{"name", s.name},
                      {"slug", s.slug},
                      {"gt", s.gt},
                      {"setup", SetupJson(s.config, plan.stability)}});
  }
  return {{"format", "rsslam-plan-1"},
          {"kind", plan.kind},
          {"title", plan.title},
          {"successes", plan.stability.successes},
          {"max_runs", plan.stability.max_runs},
          {"first_seed", plan.stability.first_seed},
          {"setups", setups}};
}

// The plan already in `dir`, if any: the same one is rewritten, another one refused.
std::optional<nlohmann::json> ExistingPlan(const fs::path& dir, const nlohmann::json& identity) {
  const fs::path path = dir / "plan.json";
  if (!fs::exists(path)) return std::nullopt;
  std::ifstream in(path);
  const nlohmann::json old = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (old.is_discarded() || !old.is_object())
    throw InputError(path.string(), 0, "not a plan (not valid JSON)");
  nlohmann::json old_identity = old;
  old_identity.erase("rsslam");
  old_identity.erase("jobs");
  old_identity.erase("resources");
  const std::string key = FirstDifference(old_identity, identity);
  if (!key.empty()) {
    throw InputError(path.string(), 0,
                     "this folder holds another plan (" + key +
                         " differs); use another folder for a new experiment");
  }
  return old;
}

void WriteSetupFolder(const fs::path& dir, const PlannedSetup& s, const StabilityOptions& o) {
  std::error_code ec;
  fs::create_directories(dir / "results", ec);
  fs::create_directories(dir / "runs", ec);
  if (ec) throw InputError(dir.string(), 0, "cannot create folder (" + ec.message() + ")");
  nlohmann::json config = ConfigToJson(s.config);
  config.erase("seed");  // each job's --job chooses it
  WriteJsonFile((dir / "config.json").string(), config);
  CheckSetupFile(dir.string(), SetupJson(s.config, o), /*must_exist=*/false);
}

// Runs the first job of each dataset here (one at a time) and measures it.
std::vector<MeasuredJob> MeasureJobs(const fs::path& dir, const Plan& plan,
                                     const std::vector<std::vector<std::string>>& jobs,
                                     nlohmann::json* report) {
  std::vector<MeasuredJob> measured;
  std::set<std::string> datasets;
  for (size_t i = 0; i < plan.setups.size(); ++i) {
    if (!datasets.insert(plan.setups[i].config.input.dataset).second) continue;
    const std::string log = (dir / "logs" / ("measure-job" + std::to_string(i) + ".log")).string();
    std::printf("measuring job %zu (%s, seed %llu) here: ", i, plan.setups[i].name.c_str(),
                static_cast<unsigned long long>(plan.stability.first_seed));
    std::fflush(stdout);
    // A finished job would end at once (a plan cut short after measuring): run it again, which
    // gives the same outcome (the runs are seeded), to measure it.
    std::remove(
        RunResultPath((dir / plan.setups[i].slug).string(), plan.stability.first_seed).c_str());
    const MeasuredJob m = RunMeasuredJob(jobs[i], log);
    if (m.exit_code != 0) {
      throw InputError(log, 0,
                       "the measured job " + std::to_string(i) + " failed (exit code " +
                           std::to_string(m.exit_code) + "): " + ShellLine(jobs[i]));
    }
    std::printf("%.1f s, %.1f CPU s, peak RSS %.0f MB\n", m.wall_s, m.cpu_s, m.peak_rss_mb);
    report->push_back({{"job", i},
                       {"setup", plan.setups[i].slug},
                       {"wall_s", m.wall_s},
                       {"cpu_s", m.cpu_s},
                       {"peak_rss_mb", m.peak_rss_mb}});
    measured.push_back(m);
  }
  return measured;
}

}  // namespace

nlohmann::json SetupJson(const RunConfig& config, const StabilityOptions& stability) {
  nlohmann::json j = ConfigToJson(config);
  j.erase("seed");
  j["input"]["dataset"] = Absolute(config.input.dataset);
  j["first_seed"] = stability.first_seed;
  return j;
}

void CheckSetupFile(const std::string& out, const nlohmann::json& setup, bool must_exist) {
  const fs::path path = fs::path(out) / "setup.json";
  const bool has_runs = !ReadStabilityCsv((fs::path(out) / "stability.csv").string()).empty() ||
                        !ReadRunResults(out).empty();
  if (!fs::exists(path)) {
    if (must_exist) throw InputError(path.string(), 0, "missing: not a setup folder of a plan");
    WriteJsonFile(path.string(), setup);
    return;
  }
  if (!has_runs && !must_exist) {
    WriteJsonFile(path.string(), setup);
    return;
  }
  std::ifstream in(path);
  nlohmann::json old;
  try {
    old = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path.string(), 0, std::string("not valid JSON: ") + e.what());
  }
  const std::string key = FirstDifference(old, setup);
  if (!key.empty()) {
    throw InputError(path.string(), 0,
                     "the runs in this folder were made with another value of option " + key +
                         "; use another --out to start a new experiment");
  }
}

std::string RunResultPath(const std::string& setup_dir, uint64_t seed) {
  char name[40];
  std::snprintf(name, sizeof(name), "seed_%04llu.csv", static_cast<unsigned long long>(seed));
  return (fs::path(setup_dir) / "results" / name).string();
}

void WriteRunResult(const std::string& path, const StabilityRun& run) {
  // A task killed at any point leaves either no file or the whole one: the row goes to a
  // temporary file of this process, is synced, then renamed over the result (atomic on POSIX).
  const std::string tmp = path + ".tmp" + std::to_string(::getpid());
  const std::string text = StabilityCsvHeader() + "\n" + StabilityCsvRow(run) + "\n";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw InputError(tmp, 0, std::string("cannot open: ") + std::strerror(errno));
  const bool ok = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()) &&
                  ::fsync(fd) == 0;
  ::close(fd);
  if (!ok || std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw InputError(path, 0, std::string("cannot write the result: ") + std::strerror(errno));
  }
}

std::map<uint64_t, StabilityRun> ReadRunResults(const std::string& setup_dir) {
  std::map<uint64_t, StabilityRun> runs;
  const fs::path dir = fs::path(setup_dir) / "results";
  if (!fs::is_directory(dir)) return runs;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    // Only finished files (seed_NNNN.csv); a temporary of a killed task is ignored.
    if (name.rfind("seed_", 0) != 0 || e.path().extension() != ".csv") continue;
    const std::vector<StabilityRun> rows = ReadStabilityCsv(e.path().string());
    if (rows.size() != 1 || RunResultPath(setup_dir, rows[0].seed) != e.path().string()) {
      throw InputError(e.path().string(), 0, "expected the header and the row of this seed");
    }
    runs[rows[0].seed] = rows[0];
  }
  return runs;
}

void WritePlan(const std::string& dir_arg, const Plan& given) {
  given.stability.Check();
  if (given.stability.successes < 1) throw InputError("", 0, "--successes must be >= 1 for a plan");
  // The jobs run anywhere (another working folder, another host): absolute paths only.
  Plan plan = given;
  for (PlannedSetup& s : plan.setups) {
    s.gt = Absolute(s.gt);
    s.config.input.dataset = Absolute(s.config.input.dataset);
    s.config.input.calibration = Absolute(s.config.input.calibration);
  }
  if (plan.setups.empty()) throw InputError("", 0, "a plan needs at least one setup");
  const fs::path dir = Absolute(dir_arg);
  // #SBATCH lines cannot quote: the folder's path must be one word.
  if (dir.string().find_first_of(" \t'\"\\$`") != std::string::npos)
    throw InputError(dir.string(), 0, "the plan folder's path must not contain spaces or quotes");
  const nlohmann::json identity = PlanIdentity(plan);
  const std::optional<nlohmann::json> old = ExistingPlan(dir, identity);
  std::error_code ec;
  fs::create_directories(dir / "logs", ec);
  if (ec) throw InputError(dir.string(), 0, "cannot create folder (" + ec.message() + ")");

  const std::string rsslam = SelfPath();
  std::vector<std::vector<std::string>> jobs;
  for (const PlannedSetup& s : plan.setups) WriteSetupFolder(dir / s.slug, s, plan.stability);
  // Seed-major: the first seeds of every setup run first, so a partial collect (or a throttled
  // array) already has an outcome for each setup.
  for (int k = 0; k < plan.stability.max_runs; ++k) {
    for (const PlannedSetup& s : plan.setups) {
      jobs.push_back(
          JobArgs(rsslam, dir / s.slug, s, plan.stability, plan.stability.first_seed + k));
    }
  }
  {
    std::ofstream out(dir / "jobs.txt");
    for (const auto& j : jobs) out << ShellLine(j) << "\n";
    if (!out) throw InputError((dir / "jobs.txt").string(), 0, "cannot write");
  }
  nlohmann::json plan_json = identity;
  plan_json["rsslam"] = rsslam;
  plan_json["jobs"] = jobs.size();
  if (old && old->contains("resources")) {
    plan_json["resources"] = (*old)["resources"];  // measured when first planned
  } else {
    nlohmann::json measured = nlohmann::json::array();
    const TaskResources r = ResourcesFromMeasurements(MeasureJobs(dir, plan, jobs, &measured));
    plan_json["resources"] = ResourcesJson(r);
    plan_json["resources"]["measured"] = measured;
  }
  const TaskResources r = ResourcesFromJson(plan_json["resources"]);
  WriteLaunchers(dir.string(), static_cast<int>(jobs.size()), r, "rsslam-" + plan.kind,
                 kSlurmThrottle);
  WriteJsonFile((dir / "plan.json").string(), plan_json);
  std::printf(
      "planned %zu runs (%zu setup%s x %d seeds) in %s\n  per task: %d CPU%s, %d MB, %d min\n"
      "  run:     bash %s/run-parallel.sh   or   sbatch %s/run-slurm.sbatch\n"
      "  collect: rsslam stability --collect %s\n",
      jobs.size(), plan.setups.size(), plan.setups.size() == 1 ? "" : "s", plan.stability.max_runs,
      dir.string().c_str(), r.cpus, r.cpus == 1 ? "" : "s", r.mem_mb, r.time_min,
      dir.string().c_str(), dir.string().c_str(), dir.string().c_str());
}

}  // namespace rsslam::app

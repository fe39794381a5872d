#include "stability_runner.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "rsslam/io/trajectory_io.h"
#include "rsslam/util/error.h"
#include "rsslam/util/text.h"

namespace rsslam::app {
namespace {

namespace fs = std::filesystem;

constexpr const char* kColumns[] = {
    "seed",        "success",           "frames",       "tracked", "lost",
    "relocalised", "reinitialisations", "keyframes",    "wall_s",  "frames_per_s",
    "ate_rmse_m",  "hedborg_m2",        "hedborg_per_m"};
constexpr size_t kColumnCount = sizeof(kColumns) / sizeof(kColumns[0]);

// The shortest of 15 or 17 significant digits that reads back as the same double: a collected
// experiment (rows read from files) then has the same numbers as one run in one process.
std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.15g", v);
  if (std::strtod(buf, nullptr) != v) std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}
std::string Num(const std::optional<double>& v) { return v ? Num(*v) : std::string(); }

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out(1);
  for (char c : line) {
    if (c == ',')
      out.emplace_back();
    else if (c != '\r')
      out.back() += c;
  }
  return out;
}

// Reads the file; drops a last line without '\n' (a write cut short) and returns the byte length
// of the complete lines.
std::vector<std::pair<int, std::string>> CompleteLines(const std::string& path, size_t* bytes) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  std::vector<std::pair<int, std::string>> lines;
  size_t begin = 0;
  int number = 1;
  *bytes = 0;
  while (true) {
    const size_t end = text.find('\n', begin);
    if (end == std::string::npos) break;
    lines.emplace_back(number++, text.substr(begin, end - begin));
    begin = end + 1;
    *bytes = begin;
  }
  return lines;
}

// Appends whole lines with one write(2) each, so a killed process leaves at most a torn last line
// (dropped on reading), never a mixed one.
class CsvAppender {
 public:
  explicit CsvAppender(const std::string& path) : path_(path) {
    size_t bytes = 0;
    const bool existed = fs::exists(path);
    if (existed) {
      CompleteLines(path, &bytes);
      std::error_code ec;
      if (fs::file_size(path, ec) != bytes) fs::resize_file(path, bytes, ec);
      if (ec) throw InputError(path, 0, "cannot truncate a torn last line: " + ec.message());
    }
    fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd_ < 0)
      throw InputError(path, 0, std::string("cannot open for writing: ") + std::strerror(errno));
    if (bytes == 0) Append(StabilityCsvHeader());
  }
  ~CsvAppender() {
    if (fd_ >= 0) ::close(fd_);
  }
  CsvAppender(const CsvAppender&) = delete;
  CsvAppender& operator=(const CsvAppender&) = delete;

  void Append(const std::string& line) {
    const std::string text = line + "\n";
    const ssize_t n = ::write(fd_, text.data(), text.size());
    if (n != static_cast<ssize_t>(text.size())) {
      throw InputError(path_, 0, std::string("write failed: ") + std::strerror(errno));
    }
    ::fdatasync(fd_);
  }

 private:
  std::string path_;
  int fd_ = -1;
};

// Bookkeeping of one experiment while it runs (guarded by the runner's mutex).
struct ExperimentState {
  const StabilityExperiment* experiment = nullptr;
  std::map<uint64_t, StabilityRun> done;  // by seed
  std::set<uint64_t> running;
  std::unique_ptr<CsvAppender> csv;
  int resumed = 0;

  uint64_t first() const { return experiment->options.first_seed; }
  uint64_t needed_end() const { return NeededSeedEnd(done, experiment->options); }
  std::optional<uint64_t> NextSeed() const {
    for (uint64_t s = first(); s < needed_end(); ++s) {
      if (!done.count(s) && !running.count(s)) return s;
    }
    return std::nullopt;
  }
  // True when `seed` must run even if every running run succeeds; false when it only might be
  // needed (speculation, worth a free job but not before certain work elsewhere).
  bool CertainlyNeeded(uint64_t seed) const {
    int successes = 0;
    for (uint64_t s = first(); s < seed; ++s) {
      const auto it = done.find(s);
      if (running.count(s) || (it != done.end() && it->second.success)) ++successes;
    }
    return successes < experiment->options.successes;
  }
};

nlohmann::json Optional(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

}  // namespace

void StabilityOptions::Check() const {
  if (successes < 0) throw InputError("", 0, "--successes must be >= 0");
  if (max_runs < 1) throw InputError("", 0, "--max-runs must be >= 1");
  if (successes > max_runs) {
    throw InputError("", 0,
                     "--successes " + std::to_string(successes) +
                         " can never be reached in --max-runs " + std::to_string(max_runs) +
                         " runs");
  }
}

std::string StabilityCsvHeader() {
  std::string h;
  for (size_t i = 0; i < kColumnCount; ++i) h += (i ? "," : "") + std::string(kColumns[i]);
  return h;
}

std::string StabilityCsvRow(const StabilityRun& r) {
  std::ostringstream s;
  s << r.seed << ',' << (r.success ? 1 : 0) << ',' << r.frames << ',' << r.tracked << ',' << r.lost
    << ',' << r.relocalised << ',' << r.reinitialisations << ',' << r.keyframes << ','
    << Num(r.wall_s) << ',' << Num(r.frames_per_s) << ',' << Num(r.ate_rmse_m) << ','
    << Num(r.hedborg_m2) << ',' << Num(r.hedborg_per_m);
  return s.str();
}

std::vector<StabilityRun> ReadStabilityCsv(const std::string& path) {
  if (!fs::exists(path)) return {};
  size_t bytes = 0;
  const auto lines = CompleteLines(path, &bytes);
  if (lines.empty()) return {};
  if (Trim(lines[0].second) != StabilityCsvHeader()) {
    throw InputError(path, 1, "expected the header '" + StabilityCsvHeader() + "'");
  }
  std::vector<StabilityRun> runs;
  std::set<uint64_t> seeds;
  for (size_t i = 1; i < lines.size(); ++i) {
    const int ln = lines[i].first;
    if (Trim(lines[i].second).empty()) continue;
    const std::vector<std::string> f = SplitCsv(lines[i].second);
    if (f.size() != kColumnCount) {
      throw InputError(path, ln,
                       "expected " + std::to_string(kColumnCount) +
                           " comma-separated fields, found " + std::to_string(f.size()));
    }
    StabilityRun r;
    auto integer = [&](size_t c) { return ParseInteger(Trim(f[c]), path, ln, kColumns[c]); };
    auto real = [&](size_t c) { return ParseFiniteDouble(Trim(f[c]), path, ln, kColumns[c]); };
    auto maybe = [&](size_t c) -> std::optional<double> {
      if (Trim(f[c]).empty()) return std::nullopt;
      return real(c);
    };
    const long long seed = integer(0);
    if (seed < 0) throw InputError(path, ln, "expected a seed >= 0");
    r.seed = static_cast<uint64_t>(seed);
    const long long ok = integer(1);
    if (ok != 0 && ok != 1) throw InputError(path, ln, "expected success 0 or 1");
    r.success = ok == 1;
    r.frames = integer(2);
    r.tracked = integer(3);
    r.lost = integer(4);
    r.relocalised = integer(5);
    r.reinitialisations = integer(6);
    r.keyframes = integer(7);
    r.wall_s = real(8);
    r.frames_per_s = real(9);
    r.ate_rmse_m = maybe(10);
    r.hedborg_m2 = maybe(11);
    r.hedborg_per_m = maybe(12);
    if (r.success != (r.lost == 0)) {
      throw InputError(path, ln, "success must be 1 exactly when lost is 0");
    }
    if (!seeds.insert(r.seed).second) {
      throw InputError(path, ln, "seed " + std::to_string(r.seed) + " appears twice");
    }
    runs.push_back(r);
  }
  return runs;
}

uint64_t NeededSeedEnd(const std::map<uint64_t, StabilityRun>& done, const StabilityOptions& o) {
  const uint64_t first = o.first_seed, end = first + static_cast<uint64_t>(o.max_runs);
  int successes = 0;
  for (const auto& [seed, run] : done) {
    if (seed < first || seed >= end) continue;
    if (run.success && ++successes == o.successes) return seed + 1;
  }
  return o.successes == 0 ? first : end;
}

StabilityResult StabilityFromRuns(const std::map<uint64_t, StabilityRun>& done,
                                  const StabilityOptions& o) {
  StabilityResult r;
  // Counted: the runs in seed order from the first seed up to the first missing one (all the
  // needed seeds when complete).
  const uint64_t end = NeededSeedEnd(done, o);
  std::vector<bool> outcomes;
  uint64_t s = o.first_seed;
  for (; s < end && done.count(s); ++s) {
    r.counted.push_back(done.at(s));
    outcomes.push_back(done.at(s).success);
  }
  r.complete = s == end;
  for (uint64_t m = s; m < end; ++m) {
    if (!done.count(m)) r.missing.push_back(m);
  }
  for (const auto& [seed, run] : done) {
    if (seed < o.first_seed || seed >= s) r.ignored.push_back(run);
  }
  r.stats = eval::StabilityFromOutcomes(outcomes);
  return r;
}

std::vector<StabilityResult> RunStabilityExperiments(
    const std::vector<StabilityExperiment>& experiments, int jobs, std::atomic<bool>* stop,
    const RunReport& report) {
  if (jobs < 1) throw InputError("", 0, "--jobs must be >= 1");
  std::vector<ExperimentState> states(experiments.size());
  for (size_t e = 0; e < experiments.size(); ++e) {
    experiments[e].options.Check();
    ExperimentState& st = states[e];
    st.experiment = &experiments[e];
    for (const StabilityRun& r : ReadStabilityCsv(experiments[e].csv_path)) st.done[r.seed] = r;
    st.resumed = static_cast<int>(st.done.size());
    st.csv = std::make_unique<CsvAppender>(experiments[e].csv_path);
  }

  std::mutex mutex;
  std::exception_ptr error;
  auto worker = [&] {
    while (true) {
      size_t e = 0;
      uint64_t seed = 0;
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (stop->load()) return;
        // Certainly needed runs first, then speculative ones; within each, the lowest seed
        // offset, then list order (so J jobs spread over the experiments).
        bool found = false, found_certain = false;
        uint64_t best_offset = 0;
        for (size_t i = 0; i < states.size(); ++i) {
          const auto s = states[i].NextSeed();
          if (!s) continue;
          const bool certain = states[i].CertainlyNeeded(*s);
          const uint64_t offset = *s - states[i].first();
          if (!found || (certain && !found_certain) ||
              (certain == found_certain && offset < best_offset)) {
            found = true;
            found_certain = certain;
            best_offset = offset;
            e = i;
            seed = *s;
          }
        }
        if (!found) return;
        states[e].running.insert(seed);
      }
      std::optional<StabilityRun> run;
      try {
        run = experiments[e].run(seed, stop);
        if (run) run->seed = seed;
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
        stop->store(true);
        states[e].running.erase(seed);
        return;
      }
      std::lock_guard<std::mutex> lock(mutex);
      states[e].running.erase(seed);
      if (!run) return;  // interrupted: not recorded
      try {
        states[e].csv->Append(StabilityCsvRow(*run));
      } catch (...) {
        if (!error) error = std::current_exception();
        stop->store(true);
        return;
      }
      states[e].done[seed] = *run;
      if (report) report(experiments[e], *run);
    }
  };
  std::vector<std::thread> threads;
  for (int j = 1; j < jobs; ++j) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();
  if (error) std::rethrow_exception(error);

  std::vector<StabilityResult> results;
  for (const ExperimentState& st : states) {
    results.push_back(StabilityFromRuns(st.done, st.experiment->options));
    results.back().resumed = st.resumed;
  }
  return results;
}

nlohmann::json StabilitySummaryJson(const StabilityResult& result, const StabilityOptions& o) {
  const eval::StabilityStats& s = result.stats;
  nlohmann::json j;
  j["successes_wanted"] = o.successes;
  j["max_runs"] = o.max_runs;
  j["first_seed"] = o.first_seed;
  j["complete"] = result.complete;
  j["successes"] = s.successes;
  j["runs"] = s.runs;
  j["runs_after_last_success"] = s.runs_after_last_success;
  j["runs_per_success"] = s.runs_per_success;
  j["mean_runs"] = Optional(s.mean_runs);
  j["std_runs"] = Optional(s.std_runs);
  j["success_rate"] =
      s.runs > 0 ? nlohmann::json(double(s.successes) / s.runs) : nlohmann::json(nullptr);
  j["runs_resumed_from_csv"] = result.resumed;
  j["runs_not_counted"] = result.ignored.size();
  // Trajectory errors over the counted successful runs (a lost run's trajectory has holes).
  auto over_successes = [&](auto field) {
    std::vector<double> v;
    for (const StabilityRun& r : result.counted) {
      if (r.success && (r.*field)) v.push_back(*(r.*field));
    }
    nlohmann::json out = {{"n", v.size()}};
    if (v.empty()) return out;
    double sum = 0, lo = v[0], hi = v[0];
    for (double x : v) {
      sum += x;
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
    out["mean"] = sum / v.size();
    out["min"] = lo;
    out["max"] = hi;
    return out;
  };
  j["ate_rmse_m"] = over_successes(&StabilityRun::ate_rmse_m);
  j["hedborg_m2"] = over_successes(&StabilityRun::hedborg_m2);
  j["hedborg_per_m"] = over_successes(&StabilityRun::hedborg_per_m);
  nlohmann::json runs = nlohmann::json::array();
  for (const StabilityRun& r : result.counted) {
    runs.push_back({{"seed", r.seed},
                    {"success", r.success},
                    {"frames", r.frames},
                    {"lost", r.lost},
                    {"reinitialisations", r.reinitialisations},
                    {"frames_per_s", r.frames_per_s},
                    {"ate_rmse_m", Optional(r.ate_rmse_m)},
                    {"hedborg_m2", Optional(r.hedborg_m2)},
                    {"hedborg_per_m", Optional(r.hedborg_per_m)}});
  }
  j["counted_runs"] = runs;
  return j;
}

void WriteJsonFile(const std::string& path, const nlohmann::json& j) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw InputError(path, 0, "cannot open file for writing");
    out << j.dump(2) << "\n";
    if (!out) throw InputError(path, 0, "write failed");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw InputError(path, 0, "cannot write file: " + ec.message());
}

// --- one run ---

eval::TrajectoryInput LoadGroundTruth(const std::string& path) {
  TrajectoryFile f = ReadTrajectoryFile(path, GuessTrajectoryFormat(path));
  return eval::TrajectoryInput{path, std::move(f.poses), std::move(f.frame_index), f.has_times};
}

eval::EvalOptions RunEvalOptions() {
  eval::EvalOptions o;
  o.association = eval::AssociationKind::kTime;
  o.alignment = eval::AlignmentKind::kSim3;
  o.compute_rpe = false;
  return o;
}

std::string SeedRunDir(const std::string& runs_dir, uint64_t seed) {
  char name[32];
  std::snprintf(name, sizeof(name), "seed_%04llu", static_cast<unsigned long long>(seed));
  return (fs::path(runs_dir) / name).string();
}

std::optional<StabilityRun> RunSeed(const SeededRunSpec& spec, uint64_t seed,
                                    const std::atomic<bool>* stop) {
  RunRequest request;
  request.config = spec.config;
  request.config.system.seed = seed;
  if (spec.depth_threads > 0) request.config.system.depth.num_threads = spec.depth_threads;
  request.out_dir = SeedRunDir(spec.runs_dir, seed);
  request.quiet = true;
  request.observers = spec.observers;
  const RunOutcome out = RunOnDataset(request, stop);
  if (out.interrupted) return std::nullopt;
  if (!out.error.empty()) throw InputError(spec.config.input.dataset, 0, out.error);
  StabilityRun r;
  r.seed = seed;
  r.frames = out.stats.frames;
  r.tracked = out.stats.tracked;
  r.lost = out.stats.lost;
  r.relocalised = out.stats.relocalised;
  r.reinitialisations = out.stats.reinitialisations;
  r.keyframes = out.stats.keyframes;
  r.success = out.stats.lost == 0;
  r.wall_s = out.wall_s;
  r.frames_per_s = out.frames_per_s;
  if (spec.gt) {
    try {
      const TrajectoryFile est =
          ReadTumTrajectory((fs::path(request.out_dir) / "trajectory.txt").string());
      const eval::TrajectoryInput e{"trajectory.txt", est.poses, est.frame_index, true};
      const eval::EvalResult ev = eval::Evaluate(*spec.gt, e, RunEvalOptions());
      r.ate_rmse_m = ev.ate_m.rmse;
      r.hedborg_m2 = ev.hedborg.area_m2;
      r.hedborg_per_m = ev.hedborg.per_length_m;
    } catch (const InputError&) {
      // Too few tracked frames to compare: the errors stay absent, the run is still recorded.
    }
  }
  return r;
}

}  // namespace rsslam::app

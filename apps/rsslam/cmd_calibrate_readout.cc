// rsslam calibrate-readout: estimates a sequence's rolling-shutter readout time t_r, so users of
// phones and webcams need not know it. The system runs once per candidate readout on a grid and
// per seed of the random initial depth (each run its own System, synchronous, so runs of one
// seed differ only in t_r); a run is scored frame by frame by its tracking cost (the normalised
// photometric residual of eqs. 2.15–2.17 at convergence) over the frames tracked after the
// bootstrap, when rectification is on (`--rolling-shutter aware` scores the raw frames' rows at
// their own times instead; docs/calibration.md compares the two). The readout that explains the
// images best gives the lowest mean cost; rs/readout_search.h chooses
// it, says the curve's shape and gives a confidence interval from a bootstrap over frames and
// seeds. Candidates that are not shorter than the dataset's frame interval are impossible
// (eq. 2.6) and not run. Every run's files stay in --out/runs/; runs.csv (one row per run,
// written as each finishes), readout.csv (one row per candidate, sorted by readout) and
// readout.json hold the scores and the estimate.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "commands.h"
#include "interrupt.h"
#include "option_table.h"
#include "rsslam/io/dataset_calibration.h"
#include "rsslam/rs/readout_search.h"
#include "rsslam/util/error.h"
#include "run_pipeline.h"

namespace rsslam::app {
namespace {

namespace fs = std::filesystem;

struct CalibrateReadoutFlags {
  std::shared_ptr<OptionFlags> options;  // all but --readout (what is estimated) and --runner
  std::string out;
  double min_s = 0.0;
  double max_s = -1.0;  // -1: kMaxOfInterval of the dataset's frame interval
  int steps = 7;
  int jobs = 2;
  int seeds = 1;
  int zoom = 4;  // second-stage candidates about a single dip's best (0: none)
  double level = 0.9;
  bool quiet = false;
};

// The default longest candidate, as a fraction of the frame interval: a readout takes at most
// the interval less the vertical blanking, which is never zero.
constexpr double kMaxOfInterval = 0.97;

// Per-frame tracking cost of the frames tracked after the first `skip_frames` (the bootstrap,
// which tracks the raw rows whatever t_r is; NaN elsewhere), and the frames lost.
class CostCollector : public system::Observer {
 public:
  explicit CostCollector(int skip_frames) : skip_frames_(skip_frames) {}
  void OnFrame(const system::FrameResult& r) override {
    const long position = seen_++;
    costs_.push_back(std::numeric_limits<double>::quiet_NaN());
    if (r.state == system::FrameState::kLost) {
      ++lost_;
      return;
    }
    if (position >= skip_frames_ && r.state == system::FrameState::kTracked &&
        std::isfinite(r.final_cost))
      costs_.back() = r.final_cost;
  }
  const std::vector<double>& costs() const { return costs_; }
  long lost() const { return lost_; }

 private:
  int skip_frames_;
  long seen_ = 0, lost_ = 0;
  std::vector<double> costs_;
};

struct Job {
  double readout_s = 0.0;
  int seed_index = 0;
};

struct JobResult {
  rs::ReadoutRun run;
  double frames_per_s = 0.0;
  bool done = false;
};

std::string RunDirName(const Job& job) {
  char name[64];
  std::snprintf(name, sizeof(name), "readout_%06.2fms_seed%d", 1000.0 * job.readout_s,
                job.seed_index);
  return name;
}

// The candidates shorter than the frame interval; says which were dropped.
std::vector<double> PossibleCandidates(const std::vector<double>& grid, double interval_s) {
  std::vector<double> out;
  for (double t : grid) {
    if (!(interval_s > 0) || t < interval_s * (1.0 - 1e-9)) out.push_back(t);
  }
  if (out.size() < grid.size()) {
    std::fprintf(stderr,
                 "rsslam: warning: %zu candidate readout%s at or above the frame interval "
                 "(%.1f ms, the median of the dataset's timestamps) %s impossible and not scored\n",
                 grid.size() - out.size(), grid.size() - out.size() == 1 ? "" : "s",
                 1000 * interval_s, grid.size() - out.size() == 1 ? "is" : "are");
  }
  if (out.size() < 2)
    throw InputError("", 0,
                     "fewer than 2 candidate readouts below the frame interval: lower --max");
  return out;
}

// Runs every job on `f.jobs` threads, a row of `csv` for each as it finishes; results[i] for
// jobs[i] (done false if interrupted).
std::vector<JobResult> RunJobs(const CalibrateReadoutFlags& f, const RunConfig& base,
                               const std::vector<Job>& jobs, const fs::path& out,
                               std::ostream& csv) {
  std::vector<JobResult> results(jobs.size());
  std::atomic<size_t> next{0}, finished{0};
  std::atomic<bool>* stop = InterruptFlag();
  std::mutex mutex;  // csv, stdout, first_error
  std::exception_ptr first_error;
  auto worker = [&] {
    for (size_t i = next++; i < jobs.size(); i = next++) {
      if (stop->load()) return;
      try {
        RunRequest request;
        request.config = base;
        request.config.input.readout_s = jobs[i].readout_s;
        request.config.system.seed = base.system.seed + static_cast<uint64_t>(jobs[i].seed_index);
        request.out_dir = (out / "runs" / RunDirName(jobs[i])).string();
        request.quiet = true;
        CostCollector costs(base.system.bootstrap.frames);
        request.observers = {&costs};
        const RunOutcome o = RunOnDataset(request, stop);
        if (o.interrupted) return;
        JobResult& r = results[i];
        r.run = {jobs[i].readout_s, costs.costs(), costs.lost()};
        r.frames_per_s = o.frames_per_s;
        r.done = true;
        long scored = 0;
        for (double c : r.run.frame_costs) scored += std::isfinite(c);
        std::lock_guard<std::mutex> lock(mutex);
        const uint64_t seed = request.config.system.seed;
        csv << jobs[i].readout_s << ',' << seed << ',' << rs::MeanScoredCost(r.run) << ',' << scored
            << ',' << r.run.lost_frames << ',' << r.frames_per_s << '\n'
            << std::flush;
        if (!f.quiet) {
          std::printf("   run %zu/%zu done (t_r %.2f ms, seed %llu)\n", ++finished, jobs.size(),
                      1000 * jobs[i].readout_s, static_cast<unsigned long long>(seed));
          std::fflush(stdout);
        }
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!first_error) first_error = std::current_exception();
        stop->store(true);
        return;
      }
    }
  };
  std::vector<std::thread> threads;
  for (int j = 0; j < std::min<int>(f.jobs, static_cast<int>(jobs.size())); ++j)
    threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  if (first_error) std::rethrow_exception(first_error);
  return results;
}

void WriteResults(const CalibrateReadoutFlags& f, const RunConfig& base, double interval_s,
                  const std::vector<rs::ReadoutCandidate>& c, const rs::ReadoutEstimate& e,
                  const fs::path& out) {
  std::ofstream csv(out / "readout.csv");
  csv << "readout_s,mean_cost,seed_spread,scored_frames,lost_frames,mean_lost_frames\n";
  for (const auto& k : c) {
    csv << k.readout_s << ',' << k.score << ',' << k.seed_spread << ',' << k.scored_frames << ','
        << k.lost_frames << ',' << k.mean_lost_frames << '\n';
  }
  nlohmann::json j;
  j["dataset"] = base.input.dataset;
  j["rolling_shutter"] = system::ToString(base.system.rolling_shutter.mode);
  j["seed"] = base.system.seed;
  j["seeds"] = f.seeds;
  j["frame_interval_s"] = interval_s;
  j["readout_s"] = e.readout_s;
  j["interval_s"] = {e.interval_low_s, e.interval_high_s};
  j["interval_level"] = f.level;
  j["tied_s"] = {e.tied_low_s, e.tied_high_s};
  j["refined"] = e.refined;
  if (e.refined) j["vee_vertex_s"] = e.vee_s;
  j["at_grid_edge"] = e.at_grid_edge;
  j["shape"] = rs::ToString(e.shape);
  j["spread"] = e.spread;
  j["noise"] = e.noise;
  j["contrast"] = e.contrast;
  j["dips_s"] = nlohmann::json::array();
  for (int d : e.dips) j["dips_s"].push_back(c[d].readout_s);
  j["candidates"] = nlohmann::json::array();
  for (const auto& k : c) {
    j["candidates"].push_back({{"readout_s", k.readout_s},
                               {"mean_cost", k.score},
                               {"seed_spread", k.seed_spread},
                               {"scored_frames", k.scored_frames},
                               {"lost_frames", k.lost_frames}});
  }
  std::ofstream(out / "readout.json") << j.dump(2) << "\n";
}

void PrintResults(const CalibrateReadoutFlags& f, const std::vector<rs::ReadoutCandidate>& c,
                  const rs::ReadoutEstimate& e, const fs::path& out) {
  std::printf("candidates (mean cost over %d seed%s, sorted by readout):\n", f.seeds,
              f.seeds == 1 ? "" : "s");
  std::printf("   t_r ms  mean cost  seed spread  scored  lost\n");
  for (size_t i = 0; i < c.size(); ++i) {
    std::printf("   %6.2f  %9.4f  %11.4f  %6ld  %4ld%s\n", 1000 * c[i].readout_s, c[i].score,
                c[i].seed_spread, c[i].scored_frames, c[i].lost_frames,
                static_cast<int>(i) == e.best_index ? "  <- lowest" : "");
  }
  std::printf("cost curve: %s, spread %.1f%% (lowest %.4f, highest %.4f), noise %.4f\n",
              rs::ToString(e.shape), 100 * e.spread, c[e.best_index].score,
              c[e.best_index].score * (1 + e.spread), e.noise);
  std::printf("readout time: %.2f ms, %.0f%% interval %.2f - %.2f ms (%s)\n", 1000 * e.readout_s,
              100 * f.level, 1000 * e.interval_low_s, 1000 * e.interval_high_s,
              e.refined ? "refined between grid points" : "a grid point, not refined");
  if (e.shape == rs::CurveShape::kFlat) {
    std::fprintf(stderr,
                 "rsslam: warning: the cost curve is flat (spread %.1f%%): the sequence cannot "
                 "tell readouts apart (too little motion during readout, or a global shutter)\n",
                 100 * e.spread);
  } else if (e.shape == rs::CurveShape::kSeveralDips) {
    std::string at;
    for (int d : e.dips) at += (at.empty() ? "" : ", ") + std::to_string(1000 * c[d].readout_s);
    std::fprintf(stderr,
                 "rsslam: warning: the cost curve has %zu dips (at %s ms): the sequence does not "
                 "tell these readouts apart; the estimate is the lowest grid point\n",
                 e.dips.size(), at.c_str());
  }
  if (e.at_grid_edge && c[e.best_index].readout_s == 0.0) {
    std::printf(
        "note: the lowest cost is at t_r = 0: rectification explains nothing in this "
        "sequence (a global shutter, a readout much shorter than the grid step, or "
        "motion the prediction does not follow)\n");
  } else if (e.at_grid_edge) {
    std::fprintf(stderr,
                 "rsslam: warning: the best readout is at the edge of the range; widen "
                 "--min/--max\n");
  }
  std::printf("calibration block:\nrolling_shutter:\n  readout_time_s: %.5f\n", e.readout_s);
  std::printf("outputs in %s (runs.csv, readout.csv, readout.json, runs/)\n", out.string().c_str());
}

// The calibration every run uses: the user's or the dataset's file, or (published intrinsics,
// no file) a copy written into the output folder so that its note is printed once.
std::string RunCalibrationPath(const InputOptions& input, const Dataset& dataset,
                               const fs::path& out) {
  const DatasetCalibration c = ResolveDatasetCalibration(dataset, input.calibration);
  if (c.note.empty()) return c.source;
  std::fprintf(stderr, "%s\n", c.note.c_str());
  const std::string path = (out / "calibration.yaml").string();
  WriteProjectCalibration(path, c.calibration);
  return path;
}

// The runs' options: the flags (this command's defaults rectify), the synchronous runner (runs
// of a seed then differ only in t_r).
RunConfig BaseConfig(const CalibrateReadoutFlags& f) {
  if (f.jobs < 1) throw InputError("", 0, "--jobs must be >= 1");
  if (f.seeds < 1) throw InputError("", 0, "--seeds must be >= 1");
  if (f.zoom < 0) throw InputError("", 0, "--zoom must be >= 0");
  if (!(f.level > 0.0 && f.level < 1.0)) throw InputError("", 0, "--level must be in (0, 1)");
  RunConfig base = f.options->Config("");
  if (base.input.dataset.empty()) throw InputError("", 0, "--dataset is required");
  if (base.system.rolling_shutter.mode == system::RollingShutterMode::kOff)
    throw InputError("", 0,
                     "--rolling-shutter must be a rolling-shutter mode (aware, rectify-rotation or "
                     "rectify)");
  base.system.runner.mode = system::RunnerMode::kSynchronous;
  return base;
}

// Runs every readout with every seed, appending to `runs`; false if interrupted.
bool RunStage(const CalibrateReadoutFlags& f, const RunConfig& base,
              const std::vector<double>& readouts, const fs::path& out, std::ostream& csv,
              std::vector<rs::ReadoutRun>* runs) {
  std::vector<Job> jobs;
  for (int s = 0; s < f.seeds; ++s)
    for (double t : readouts) jobs.push_back({t, s});
  const std::vector<JobResult> results = RunJobs(f, base, jobs, out, csv);
  size_t done = 0;
  for (const JobResult& r : results) {
    if (!r.done) continue;
    runs->push_back(r.run);
    ++done;
  }
  if (done == jobs.size()) return true;
  std::printf("interrupted after %zu of %zu runs of this stage (runs.csv holds them)\n", done,
              jobs.size());
  return false;
}

// Every run scores every frame position (a run that ended early has NaN beyond).
void PadFrames(std::vector<rs::ReadoutRun>* runs) {
  size_t frames = 0;
  for (const rs::ReadoutRun& r : *runs) frames = std::max(frames, r.frame_costs.size());
  for (rs::ReadoutRun& r : *runs)
    r.frame_costs.resize(frames, std::numeric_limits<double>::quiet_NaN());
}

int RunCalibrateReadout(const CalibrateReadoutFlags& f) {
  RunConfig base = BaseConfig(f);
  const Dataset dataset = OpenDataset(base.input.dataset, ToDatasetOptions(base.input));
  const double interval_s = dataset.frames->median_frame_interval_s();
  const double max_s = f.max_s >= 0 ? f.max_s : kMaxOfInterval * interval_s;
  if (!(max_s > 0)) throw InputError("", 0, "the frame interval is unknown: give --max");
  const std::vector<double> grid =
      PossibleCandidates(rs::ReadoutGrid(f.min_s, max_s, f.steps), interval_s);

  const fs::path out(f.out);
  std::error_code ec;
  fs::create_directories(out / "runs", ec);
  if (ec) throw InputError(out.string(), 0, "cannot create output folder (" + ec.message() + ")");
  base.input.calibration = RunCalibrationPath(base.input, dataset, out);
  std::ofstream csv(out / "runs.csv");
  if (!csv) throw InputError((out / "runs.csv").string(), 0, "cannot write");
  csv << "readout_s,seed,mean_cost,scored_frames,lost_frames,frames_per_s\n" << std::flush;
  std::printf(
      "== calibrate-readout: %zu candidate readouts from %.1f to %.1f ms (frame interval "
      "%.1f ms), %d seed%s, %s, %d job%s\n",
      grid.size(), 1000 * grid.front(), 1000 * grid.back(), 1000 * interval_s, f.seeds,
      f.seeds == 1 ? "" : "s", system::ToString(base.system.rolling_shutter.mode), f.jobs,
      f.jobs == 1 ? "" : "s");
  std::fflush(stdout);

  std::vector<rs::ReadoutRun> runs;
  if (!RunStage(f, base, grid, out, csv, &runs)) return 130;
  PadFrames(&runs);
  rs::ReadoutSearchOptions search;
  search.level = f.level;
  rs::ReadoutEstimate e = rs::ChooseReadout(runs, search);
  if (f.zoom > 0 && e.shape == rs::CurveShape::kSingleDip) {
    std::vector<double> x;
    for (const auto& k : rs::ScoreCandidates(runs)) x.push_back(k.readout_s);
    const std::vector<double> zoom = rs::ZoomCandidates(x, e.best_index, f.zoom, interval_s);
    if (!zoom.empty()) {
      std::printf("== zoom: %zu more candidates from %.1f to %.1f ms about the single dip\n",
                  zoom.size(), 1000 * zoom.front(), 1000 * zoom.back());
      std::fflush(stdout);
      if (!RunStage(f, base, zoom, out, csv, &runs)) return 130;
      PadFrames(&runs);
      e = rs::ChooseReadout(runs, search);
    }
  }
  const std::vector<rs::ReadoutCandidate> c = rs::ScoreCandidates(runs);
  WriteResults(f, base, interval_s, c, e, out);
  PrintResults(f, c, e, out);
  return 0;
}

}  // namespace

void AddCalibrateReadoutCommand(CLI::App& app, Action* action) {
  auto f = std::make_shared<CalibrateReadoutFlags>();
  CLI::App* sub = app.add_subcommand(
      "calibrate-readout",
      "Estimate the rolling-shutter readout time of a sequence (the one with which its frames "
      "track with the lowest cost; rectify unless --rolling-shutter is given), "
      "with a confidence interval");
  // Rectify scores the readouts by default (docs/calibration.md: its interval holds the truth
  // where aware's does not).
  RunConfig defaults;
  defaults.system.rolling_shutter.mode = system::RollingShutterMode::kRectify;
  f->options = std::make_shared<OptionFlags>(
      sub, std::vector<std::string>{"--readout", "--runner"}, std::vector<std::string>{},
      std::vector<std::string>{}, defaults);
  sub->add_option("--out", f->out, "Output folder (runs.csv, readout.csv, readout.json, runs/)")
      ->required();
  sub->add_option("--min", f->min_s, "Shortest candidate readout (s)")->capture_default_str();
  sub->add_option("--max", f->max_s,
                  "Longest candidate readout (s); default 0.97 x the dataset's frame interval "
                  "(candidates not shorter than the interval are not scored)");
  sub->add_option("--steps", f->steps, "Candidate readouts on the grid from --min to --max")
      ->capture_default_str();
  sub->add_option("--seeds", f->seeds,
                  "Runs per candidate with seeds --seed, --seed + 1, ...: their mean cost is the "
                  "curve, and they enter the interval")
      ->capture_default_str();
  sub->add_option("--zoom", f->zoom,
                  "Second-stage candidates spread over the bracket about a single dip's best "
                  "(0: none)")
      ->capture_default_str();
  sub->add_option("--level", f->level, "Probability of the confidence interval")
      ->capture_default_str();
  sub->add_option("--jobs", f->jobs, "Runs at once (threads, each its own System)")
      ->capture_default_str();
  sub->add_flag("--quiet", f->quiet, "No progress output (warnings are still printed)");
  sub->callback([f, action] { *action = [f] { return RunCalibrateReadout(*f); }; });
}

}  // namespace rsslam::app

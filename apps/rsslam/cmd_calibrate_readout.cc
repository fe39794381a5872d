// rsslam calibrate-readout: estimates a sequence's rolling-shutter readout time t_r, so users of
// phones and webcams need not know it (issue 8). The system runs once per candidate readout on a
// grid (each run its own System, synchronous and with the same seed, so the runs differ only in
// t_r); a run is scored by its mean tracking cost (the normalised photometric residual of
// eqs. 2.15–2.17 at convergence) over the frames tracked after the bootstrap, when rectification
// is on. The readout whose rectified rows agree best with the map gives the lowest residual;
// rs/readout_search.h chooses it and refines it between grid points. Every run's files stay in
// --out/runs/ for inspection; readout.csv (one row per candidate, written as each finishes) and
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
#include "rsslam/rs/readout_search.h"
#include "rsslam/util/error.h"
#include "option_table.h"
#include "run_pipeline.h"

namespace rsslam::app {
namespace {

namespace fs = std::filesystem;

struct CalibrateReadoutFlags {
  std::shared_ptr<OptionFlags> options;  // all but --readout (what is estimated) and --runner
  std::string out;
  double min_s = 0.0;
  // 1/30 s: the longest readout a 30 Hz camera can have (the frame interval).
  double max_s = 1.0 / 30.0;
  int steps = 7;
  int jobs = 2;
};

// Mean tracking cost of the frames tracked after the first `skip_frames` (the bootstrap, which
// tracks the raw rows whatever t_r is), and the frames lost.
class CostCollector : public system::Observer {
 public:
  explicit CostCollector(int skip_frames) : skip_frames_(skip_frames) {}
  void OnFrame(const system::FrameResult& r) override {
    if (r.state == system::FrameState::kLost) {
      ++lost_;
      return;
    }
    if (seen_++ < skip_frames_ || r.state != system::FrameState::kTracked) return;
    if (std::isfinite(r.final_cost)) {
      sum_ += r.final_cost;
      ++counted_;
    }
  }
  double MeanCost() const {
    return counted_ > 0 ? sum_ / counted_ : std::numeric_limits<double>::quiet_NaN();
  }
  long lost() const { return lost_; }
  long counted() const { return counted_; }

 private:
  int skip_frames_;
  long seen_ = 0, counted_ = 0, lost_ = 0;
  double sum_ = 0.0;
};

struct CandidateRun {
  rs::ReadoutCandidate candidate;
  long scored_frames = 0;
  double frames_per_s = 0.0;
  bool done = false;
};

std::string RunDirName(double readout_s) {
  char name[64];
  std::snprintf(name, sizeof(name), "readout_%06.2fms", 1000.0 * readout_s);
  return name;
}

int RunCalibrateReadout(const CalibrateReadoutFlags& f) {
  if (f.jobs < 1) throw InputError("", 0, "--jobs must be >= 1");
  RunConfig base = f.options->Config("");
  if (base.input.dataset.empty()) throw InputError("", 0, "--dataset is required");
  // A rectifying mode by default: the readout is what rectification needs.
  if (!f.options->Given("--rolling-shutter"))
    base.system.rolling_shutter.mode = system::RollingShutterMode::kRectify;
  if (base.system.rolling_shutter.mode == system::RollingShutterMode::kOff)
    throw InputError("", 0, "--rolling-shutter must be a rectifying mode (rectify-rotation or rectify)");
  base.system.runner.mode = system::RunnerMode::kSynchronous;  // runs differ only in t_r
  const std::vector<double> grid = rs::ReadoutGrid(f.min_s, f.max_s, f.steps);

  const fs::path out(f.out);
  std::error_code ec;
  fs::create_directories(out / "runs", ec);
  if (ec) throw InputError(out.string(), 0, "cannot create output folder (" + ec.message() + ")");
  std::ofstream csv(out / "readout.csv");
  if (!csv) throw InputError((out / "readout.csv").string(), 0, "cannot write");
  csv << "readout_s,mean_cost,scored_frames,lost_frames,frames_per_s\n" << std::flush;

  std::printf("== calibrate-readout: %zu candidate readouts from %.1f to %.1f ms, %s, %d job%s\n",
              grid.size(), 1000 * f.min_s, 1000 * f.max_s,
              system::ToString(base.system.rolling_shutter.mode), f.jobs, f.jobs == 1 ? "" : "s");
  std::fflush(stdout);

  std::vector<CandidateRun> runs(grid.size());
  std::atomic<size_t> next{0};
  std::atomic<bool>* stop = InterruptFlag();
  std::mutex mutex;  // csv, stdout, first_error
  std::exception_ptr first_error;
  auto worker = [&] {
    for (size_t i = next++; i < grid.size(); i = next++) {
      if (stop->load()) return;
      try {
        RunRequest request;
        request.config = base;
        request.config.input.readout_s = grid[i];
        request.out_dir = (out / "runs" / RunDirName(grid[i])).string();
        request.quiet = true;
        CostCollector costs(base.system.bootstrap.frames);
        request.observers = {&costs};
        const RunOutcome o = RunOnDataset(request, stop);
        if (o.interrupted) return;
        CandidateRun& r = runs[i];
        r.candidate = {grid[i], costs.MeanCost(), costs.lost()};
        r.scored_frames = costs.counted();
        r.frames_per_s = o.frames_per_s;
        r.done = true;
        std::lock_guard<std::mutex> lock(mutex);
        csv << grid[i] << ',' << r.candidate.score << ',' << r.scored_frames << ','
            << r.candidate.lost_frames << ',' << r.frames_per_s << '\n'
            << std::flush;
        std::printf("   t_r %6.2f ms: mean cost %.4f over %ld frames, lost %ld\n", 1000 * grid[i],
                    r.candidate.score, r.scored_frames, r.candidate.lost_frames);
        std::fflush(stdout);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!first_error) first_error = std::current_exception();
        stop->store(true);
        return;
      }
    }
  };
  std::vector<std::thread> threads;
  for (int j = 0; j < std::min<int>(f.jobs, static_cast<int>(grid.size())); ++j)
    threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  if (first_error) std::rethrow_exception(first_error);

  std::vector<rs::ReadoutCandidate> finished;
  for (const auto& r : runs) {
    if (r.done) finished.push_back(r.candidate);
  }
  if (finished.size() < grid.size()) {
    std::printf("interrupted after %zu of %zu candidates (readout.csv holds them)\n",
                finished.size(), grid.size());
    return 130;
  }
  const rs::ReadoutEstimate e = rs::ChooseReadout(finished);
  const bool flat = e.contrast > 0.97;
  nlohmann::json j;
  j["dataset"] = base.input.dataset;
  j["rolling_shutter"] = system::ToString(base.system.rolling_shutter.mode);
  j["seed"] = base.system.seed;
  j["readout_s"] = e.readout_s;
  j["refined"] = e.refined;
  j["at_grid_edge"] = e.at_grid_edge;
  j["contrast"] = e.contrast;
  j["candidates"] = nlohmann::json::array();
  for (const auto& r : runs) {
    j["candidates"].push_back({{"readout_s", r.candidate.readout_s},
                               {"mean_cost", r.candidate.score},
                               {"scored_frames", r.scored_frames},
                               {"lost_frames", r.candidate.lost_frames}});
  }
  std::ofstream(out / "readout.json") << j.dump(2) << "\n";

  std::printf("readout time: %.2f ms%s (lowest mean cost %.4f at %.2f ms; best/worst %.3f)\n",
              1000 * e.readout_s, e.refined ? ", refined between grid points" : "",
              finished[e.best_index].score, 1000 * finished[e.best_index].readout_s, e.contrast);
  if (e.at_grid_edge && e.best_index == 0 && finished.front().readout_s == 0.0) {
    std::printf("note: the lowest residual is at t_r = 0: rectification explains nothing in this "
                "sequence (a global shutter, a readout much shorter than the grid step, or "
                "motion the prediction does not follow)\n");
  } else if (e.at_grid_edge) {
    std::printf("note: the best readout is at the edge of the range; widen --min/--max\n");
  }
  if (flat)
    std::printf("note: the residual barely changes with the readout (best/worst > 0.97): the "
                "sequence has too little motion during readout to tell\n");
  std::printf("calibration block:\nrolling_shutter:\n  readout_time_s: %.5f\n", e.readout_s);
  std::printf("outputs in %s (readout.csv, readout.json, runs/)\n", out.string().c_str());
  return 0;
}

}  // namespace

void AddCalibrateReadoutCommand(CLI::App& app, Action* action) {
  auto f = std::make_shared<CalibrateReadoutFlags>();
  CLI::App* sub = app.add_subcommand(
      "calibrate-readout",
      "Estimate the rolling-shutter readout time of a sequence (the one whose rectified frames "
      "track with the lowest residual)");
  f->options = std::make_shared<OptionFlags>(sub, std::vector<std::string>{"--readout", "--runner"});
  sub->add_option("--out", f->out, "Output folder (readout.csv, readout.json, runs/)")->required();
  sub->add_option("--min", f->min_s, "Shortest candidate readout (s)")->capture_default_str();
  sub->add_option("--max", f->max_s,
                  "Longest candidate readout (s); at most the frame interval")
      ->capture_default_str();
  sub->add_option("--steps", f->steps, "Candidate readouts on the grid from --min to --max")
      ->capture_default_str();
  sub->add_option("--jobs", f->jobs, "Runs at once (threads, each its own System)")
      ->capture_default_str();
  sub->callback([f, action] { *action = [f] { return RunCalibrateReadout(*f); }; });
}

}  // namespace rsslam::app

// rsslam demo: the thesis' experiment (chapter 4) in one command. Simulates (and caches) one
// hand-held motion (the `handheld` preset, photographs on the walls) through a synthetic room as
// a global-shutter and a rolling-shutter sequence, runs every setup (GS/off, RS/off,
// RS/rectify-rotation, RS/rectify, RS/aware when the system has it), each as a short stability
// experiment (eqs. 3.6–3.7) whose first run is evaluated against the ground truth, and prints
// one table. Writes into --out:
//   cache/<sequence>/          the simulated pair (reused while its parameters stay the same)
//   runs/<setup>/              each setup's stability.csv, stability.json and runs/seed_NNNN/
//   report/table.md, table.json, table.txt   the table
//   report/trajectories.svg    every setup's first run over the ground truth (Sim(3)-aligned)
//   report/example_frame.png   one frame raw (rolling shutter) | rectified | global shutter
//   report/index.html          the interactive report of every setup's first run (rsslam view)
// With --plan DIR the setups' runs are planned as jobs instead (stability_plan.h), collected by
// `rsslam stability --collect DIR`.
// With --dataset the same comparison runs on a user's sequence (rolling-shutter setups only; with
// --gt the errors too).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include "commands.h"
#include "demo_report.h"
#include "interrupt.h"
#include "option_table.h"
#include "report_pages.h"
#include "rsslam/eval/plot_svg.h"
#include "rsslam/image/image_io.h"
#include "rsslam/io/calibration.h"
#include "rsslam/io/trajectory_io.h"
#include "rsslam/rs/rectifier.h"
#include "rsslam/util/error.h"
#include "rsslam/util/text.h"
#include "rsslam/util/timer.h"
#include "simulate.h"
#include "stability_plan.h"
#include "stability_runner.h"

namespace rsslam::app {
namespace {

namespace fs = std::filesystem;

struct DemoFlags {
  std::string out = "demo-output";
  // The simulated sequence.
  // Hand-held motion with the statistics of recorded motion (turns, jerk): unlike the gentle
  // slow preset, the setups differ in stability as well as in accuracy.
  std::string preset = "handheld";
  int frames = 300;  // 10 s at 30 fps: several turns; with the runs below about 5 min at most
  uint64_t sequence_seed = 0;
  std::string texture = "natural";  // as simulate's --texture
  double readout_s = 0.030;         // a typical phone / webcam CMOS at 30 fps
  // The stability experiment per setup.
  int successes = 3;  // short (--full: 10); enough for mu_runs +- sigma_runs
  int max_runs = 8;   // room for a setup that loses frames on most seeds, within ~5 min
  bool full = false;
  int jobs = 2;
  // A user's sequence instead.
  std::string dataset, calib, gt;
  // --readout, --start, --max-frames, --allow-missing-tail for --dataset.
  std::shared_ptr<OptionFlags> input;
  std::vector<std::string> setups;  // subset by name
  bool resume = false;
  std::string plan;  // a folder: plan the runs for a cluster instead
};

constexpr int kFullSuccesses = 10;  // N of DESIGN.md's stability example
constexpr int kFullMaxRuns = 30;

SimulateArgs SequenceArgs(const DemoFlags& f, const fs::path& dir) {
  SimulateArgs a;
  a.out = dir.string();
  a.preset = f.preset;
  a.frames = f.frames;
  a.seed = f.sequence_seed;
  a.readout_s = f.readout_s;
  a.textures = {f.texture};
  a.quiet = true;
  return a;
}

nlohmann::json SequenceJson(const SimulateArgs& a) {
  return {{"preset", a.preset},       {"frames", a.frames}, {"seed", a.seed},
          {"readout_s", a.readout_s}, {"fps", a.fps},       {"width", a.width},
          {"height", a.height},       {"fx", a.fx},         {"texture", a.textures}};
}

// The simulated pair: rendered once per parameter set; demo_sequence.json is written last, so a
// rendering cut short is rendered again.
fs::path EnsureSequence(const DemoFlags& f, const fs::path& out) {
  char name[128];
  std::snprintf(name, sizeof(name), "%s-%df-seed%llu-readout%.4f-%s", f.preset.c_str(), f.frames,
                static_cast<unsigned long long>(f.sequence_seed), f.readout_s, f.texture.c_str());
  const fs::path dir = out / "cache" / name;
  SimulateArgs args = SequenceArgs(f, dir);
  const fs::path marker = dir / "demo_sequence.json";
  if (fs::exists(marker)) {
    std::ifstream in(marker);
    nlohmann::json old = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
    if (old == SequenceJson(args)) {
      std::printf("== sequence: cached in %s\n", dir.string().c_str());
      return dir;
    }
  }
  std::error_code ec;
  fs::remove_all(dir, ec);
  std::printf(
      "== sequence: simulating '%s', %d frames, global and rolling shutter (%.0f ms "
      "readout), into %s\n",
      f.preset.c_str(), f.frames, 1000.0 * f.readout_s, dir.string().c_str());
  std::fflush(stdout);
  Stopwatch clock;
  RunSimulate(args);
  WriteJsonFile(marker.string(), SequenceJson(args));
  std::printf("   %.1f s\n", clock.ElapsedSeconds());
  return dir;
}

// Pose at time t from a densely sampled trajectory (SLERP / linear between the two samples).
SE3 PoseAt(const Trajectory& dense, double t) {
  RSSLAM_CHECK(dense.size() >= 2);
  auto it = std::lower_bound(dense.begin(), dense.end(), t,
                             [](const StampedPose& p, double v) { return p.t < v; });
  if (it == dense.begin()) ++it;
  if (it == dense.end()) --it;
  const StampedPose& b = *it;
  const StampedPose& a = *(it - 1);
  const double s = (t - a.t) / (b.t - a.t);
  return InterpolateSlerpLinear(a.T_w_c, b.T_w_c, s);
}

struct ExampleFrame {
  int index = -1;
  double rotation_during_readout_deg = 0;
  double raw_vs_gs = 0, rectified_vs_gs = 0;  // mean |grey difference| where rectified is valid
};

// The frame with the largest rotation during its readout, rectified with the TRUE motion (the
// dense ground truth's poses at its first and last row, SLERP in between), beside the raw RS
// frame and the GS frame of the same time. Rotation-only model (eq. 3.2): exact for any depth
// under rotation, and the true translation has no keyframe-scale plane to go with it.
ExampleFrame WriteExampleFrame(const fs::path& seq, const fs::path& png) {
  const Calibration calib = LoadCalibration((seq / "rs" / "camera.yaml").string());
  const Trajectory frames = ReadTumTrajectory((seq / "rs" / "groundtruth.txt").string()).poses;
  const Trajectory dense = ReadTumTrajectory((seq / "rs" / "groundtruth_dense.txt").string()).poses;
  const double t_r = calib.rolling_shutter.readout_s;
  ExampleFrame ex;
  for (size_t k = 0; k < frames.size(); ++k) {
    const SE3 a = frames[k].T_w_c, b = PoseAt(dense, frames[k].t + t_r);
    const double deg = (a.so3().Inverse() * b.so3()).Log().norm() * 180.0 / M_PI;
    if (deg > ex.rotation_during_readout_deg || ex.index < 0) {
      ex.index = static_cast<int>(k);
      ex.rotation_during_readout_deg = deg;
    }
  }
  char name[32];
  std::snprintf(name, sizeof(name), "%06d.png", ex.index);
  const ImageF raw = LoadImageGrey((seq / "rs" / "images" / name).string()).grey;
  const ImageF gs = LoadImageGrey((seq / "gs" / "images" / name).string()).grey;
  const double t_f = frames[ex.index].t;
  const SE3 T_w_f = frames[ex.index].T_w_c;
  // Poses relative to the first-row camera: identity at t_f.
  const rs::IntraFrameMotion motion(t_f, SE3(), t_f + t_r,
                                    T_w_f.Inverse() * PoseAt(dense, t_f + t_r));
  rs::RectifierOptions ro;
  ro.model = rs::RectifyModel::kRotation;
  const rs::RowWarp warp(calib.output, calib.rolling_shutter, motion, t_f, ro);
  ImageF rectified;
  std::vector<uint8_t> valid;
  rs::RectifyImage(raw, warp, &rectified, &valid);
  ex.raw_vs_gs = MeanAbsDifference(raw, gs, valid);
  ex.rectified_vs_gs = MeanAbsDifference(rectified, gs, valid);
  SaveImagePng8(SideBySide({&raw, &rectified, &gs}), png.string());
  return ex;
}

std::vector<DemoSetup> ChooseSetups(const DemoFlags& f, bool simulated) {
  std::vector<std::string> skipped;
  std::vector<DemoSetup> setups = DemoSetups(simulated, &skipped);
  for (const std::string& s : skipped) {
    std::printf("== %s: left out (this build of the system has no such mode yet)\n", s.c_str());
  }
  if (f.setups.empty()) return setups;
  std::vector<DemoSetup> chosen;
  for (const std::string& want : f.setups) {
    bool found = false;
    for (const DemoSetup& s : setups) {
      if (s.name == want) {
        chosen.push_back(s);
        found = true;
      }
    }
    if (!found) {
      std::string known;
      for (const DemoSetup& s : setups) known += (known.empty() ? "" : ", ") + s.name;
      throw InputError("", 0,
                       "--setups: no setup '" + want + "' here (expected one of " + known + ")");
    }
  }
  return chosen;
}

// On a user's dataset whose calibration has no readout time (and no --readout), every RS/rectify
// setup equals RS/off; say so once, before the runs, rather than print identical rows silently.
void WarnIfNoReadout(const InputOptions& input, const std::vector<DemoSetup>& setups) {
  const Dataset dataset = OpenDataset(input.dataset, ToDatasetOptions(input));
  const Calibration calib = LoadRunCalibration(input, dataset);
  const double readout_s = input.readout_s >= 0 ? input.readout_s : calib.rolling_shutter.readout_s;
  for (const DemoSetup& s : setups) {
    const std::string warning = ZeroReadoutWarning(
        system::ParseRollingShutterMode(s.rolling_shutter), readout_s, calib.path);
    if (!warning.empty()) {
      std::fprintf(stderr, "%s\n", warning.c_str());
      return;
    }
  }
}

RunConfig SetupConfig(const RunConfig& base, const fs::path& seq, const DemoSetup& s) {
  RunConfig config = base;
  if (!seq.empty()) config.input.dataset = (seq / s.sequence).string();
  config.system.rolling_shutter.mode = system::ParseRollingShutterMode(s.rolling_shutter);
  return config;
}

// --plan: every setup a stability experiment of the plan, on the cached sequence.
int PlanDemo(const DemoFlags& f, const std::vector<DemoSetup>& setups, const RunConfig& base,
             const fs::path& seq, const std::string& gt, const StabilityOptions& stability) {
  Plan plan;
  plan.kind = "demo";
  plan.title = "rsslam demo";
  plan.stability = stability;
  for (const DemoSetup& s : setups)
    plan.setups.push_back({s.name, SetupSlug(s.name), SetupConfig(base, seq, s), gt});
  WritePlan(f.plan, plan);
  return 0;
}

// The stability experiment per setup (--full sets the thesis' sizes), and the flags' checks.
StabilityOptions DemoStability(DemoFlags* f) {
  if (f->full) {
    f->successes = kFullSuccesses;
    f->max_runs = kFullMaxRuns;
  }
  if (f->jobs < 1) throw InputError("", 0, "--jobs must be >= 1");
  if (f->frames < 10) throw InputError("", 0, "--frames must be at least 10");
  StabilityOptions stability;
  stability.successes = f->successes;
  stability.max_runs = f->max_runs;
  stability.Check();
  if (stability.successes < 1) throw InputError("", 0, "--successes must be >= 1 for the demo");
  return stability;
}

// One stability experiment per setup, its seeds run into runs/<setup>/runs/.
std::vector<StabilityExperiment> DemoExperiments(const DemoFlags& f,
                                                 const std::vector<DemoSetup>& setups,
                                                 const RunConfig& base, const fs::path& seq,
                                                 const std::optional<eval::TrajectoryInput>& gt,
                                                 const fs::path& runs,
                                                 const StabilityOptions& stability) {
  std::error_code ec;
  std::vector<StabilityExperiment> experiments;
  for (const DemoSetup& s : setups) {
    SeededRunSpec spec;
    spec.config = SetupConfig(base, seq, s);
    spec.runs_dir = (runs / SetupSlug(s.name) / "runs").string();
    spec.gt = gt;
    if (f.jobs > 1) spec.depth_threads = 1;  // the jobs share the cores
    fs::create_directories(spec.runs_dir, ec);
    StabilityExperiment ex;
    ex.name = s.name;
    ex.csv_path = (runs / SetupSlug(s.name) / "stability.csv").string();
    ex.options = stability;
    ex.run = [spec](uint64_t seed, const std::atomic<bool>* stop) {
      return RunSeed(spec, seed, stop);
    };
    experiments.push_back(std::move(ex));
  }
  return experiments;
}

// Runs the experiments, printing each run as it ends.
std::vector<StabilityResult> RunDemoExperiments(const std::vector<StabilityExperiment>& experiments,
                                                const StabilityOptions& stability, int jobs) {
  std::printf("== %zu setups, each until %d successful runs (at most %d runs), %d job%s at once\n",
              experiments.size(), stability.successes, stability.max_runs, jobs,
              jobs == 1 ? "" : "s");
  std::fflush(stdout);
  std::atomic<bool>* interrupt = InterruptFlag();
  return RunStabilityExperiments(
      experiments, jobs, interrupt, [](const StabilityExperiment& ex, const StabilityRun& r) {
        char ate[32] = "-";
        if (r.ate_rmse_m) std::snprintf(ate, sizeof(ate), "%.4f", *r.ate_rmse_m);
        std::printf("   %-20s seed %llu: %-4s lost %3lld/%lld, ATE %s m, %.1f frames/s\n",
                    ex.name.c_str(), static_cast<unsigned long long>(r.seed),
                    r.success ? "ok" : "LOST", static_cast<long long>(r.lost),
                    static_cast<long long>(r.frames), ate, r.frames_per_s);
        std::fflush(stdout);
      });
}

// The first run's trajectory evaluated against the ground truth, labelled for the plot.
eval::EvalResult EvaluateFirstRun(const DemoSetup& setup, const StabilityRun& first,
                                  const fs::path& runs, const eval::TrajectoryInput& gt) {
  const fs::path traj =
      fs::path(SeedRunDir((runs / SetupSlug(setup.name) / "runs").string(), first.seed)) /
      "trajectory.txt";
  const TrajectoryFile est = ReadTumTrajectory(traj.string());
  eval::EvalResult ev = eval::Evaluate(
      gt, eval::TrajectoryInput{setup.name, est.poses, est.frame_index, true}, RunEvalOptions());
  // The plot labels estimates by file base name: no '/' in the label.
  ev.est_name = setup.name;
  std::replace(ev.est_name.begin(), ev.est_name.end(), '/', ' ');
  return ev;
}

// A setup's row of the table (writing its stability.json); its first run's evaluation goes to
// plotted when there is a ground truth.
DemoRow SetupRow(const DemoSetup& setup, const StabilityResult& res,
                 const StabilityOptions& stability, const fs::path& runs,
                 const std::optional<eval::TrajectoryInput>& gt,
                 std::vector<eval::EvalResult>* plotted) {
  WriteJsonFile((runs / SetupSlug(setup.name) / "stability.json").string(),
                StabilitySummaryJson(res, stability));
  DemoRow row;
  row.setup = setup.name;
  row.stability = res.stats;
  row.successes_wanted = stability.successes;
  row.max_runs = stability.max_runs;
  row.complete = res.complete;
  if (res.counted.empty()) return row;
  const StabilityRun& first = res.counted.front();  // the first seed
  row.ate_rmse_m = first.ate_rmse_m;
  row.hedborg_m2 = first.hedborg_m2;
  row.hedborg_per_m = first.hedborg_per_m;
  row.frames = first.frames;
  row.lost = first.lost;
  row.frames_per_s = first.frames_per_s;
  if (gt && first.ate_rmse_m) plotted->push_back(EvaluateFirstRun(setup, first, runs, *gt));
  return row;
}

// What the table's columns mean, for this run's jobs and stability sizes.
std::string DemoNotes(int jobs, const StabilityOptions& stability) {
  std::ostringstream notes;
  notes << "ATE: RMSE of the first run (seed 0) after Sim(3) alignment to the ground truth; "
           "Hedborg: eq. 3.16 (triangle areas) and per reference length; lost: frames of that run "
           "reported lost; frames/s: that run's wall-clock rate with "
        << jobs << " run" << (jobs == 1 ? "" : "s")
        << " at once; mu_runs +- sigma_runs: runs per success until " << stability.successes
        << " successes (eqs. 3.6-3.7, at most " << stability.max_runs
        << " runs; a success is a run without a lost frame).";
  return notes.str();
}

void WriteTableMarkdown(const fs::path& path, const DemoFlags& f, bool simulated,
                        const std::vector<DemoRow>& rows, const std::string& notes, bool has_plot) {
  std::ofstream md(path.string());
  md << "# rsslam demo\n\n"
     << (simulated ? "Sequence: simulated '" + f.preset + "' motion, " + std::to_string(f.frames) +
                         " frames, global shutter and rolling shutter (" +
                         std::to_string(static_cast<int>(std::lround(1000 * f.readout_s))) +
                         " ms readout).\n\n"
                   : "Sequence: " + f.dataset + "\n\n")
     << DemoTableMarkdown(rows) << "\n"
     << notes << "\n";
  if (has_plot) md << "\n![trajectories](trajectories.svg)\n";
  if (simulated) {
    md << "\n![example frame](example_frame.png)\n\nExample frame: raw rolling-shutter | "
          "rectified with the true motion | global-shutter.\n";
  }
}

// The example frame into the report, its figures into table.json's j.
void ReportExampleFrame(const fs::path& seq, const fs::path& report, nlohmann::json* j) {
  const ExampleFrame ex = WriteExampleFrame(seq, report / "example_frame.png");
  (*j)["example_frame"] = {{"index", ex.index},
                           {"rotation_during_readout_deg", ex.rotation_during_readout_deg},
                           {"mean_abs_grey_difference_raw_vs_gs", ex.raw_vs_gs},
                           {"mean_abs_grey_difference_rectified_vs_gs", ex.rectified_vs_gs}};
  std::printf(
      "== example frame %d (%.2f deg rotation during readout): mean |grey - GS| raw "
      "%.2f, rectified with the true motion %.2f\n",
      ex.index, ex.rotation_during_readout_deg, ex.raw_vs_gs, ex.rectified_vs_gs);
}

// Where the demo's inputs and outputs are.
struct DemoPaths {
  fs::path report, runs;
  fs::path seq;         // the simulated pair, or empty for a user's dataset
  std::string gt_path;  // or empty
};

// The report: table.txt/.md/.json, trajectories.svg, example_frame.png, index.html; prints the
// table. Returns the command's exit code (130 when interrupted).
int WriteDemoReport(const DemoFlags& f, const DemoPaths& p, const std::vector<DemoSetup>& setups,
                    const std::vector<StabilityResult>& results,
                    const std::optional<eval::TrajectoryInput>& gt,
                    const StabilityOptions& stability, const Stopwatch& clock) {
  const bool simulated = !p.seq.empty();
  std::vector<DemoRow> rows;
  std::vector<eval::EvalResult> plotted;
  for (size_t i = 0; i < setups.size(); ++i)
    rows.push_back(SetupRow(setups[i], results[i], stability, p.runs, gt, &plotted));

  const std::string table = DemoTableText(rows);
  const std::string notes = DemoNotes(f.jobs, stability);
  std::ofstream((p.report / "table.txt").string()) << table;
  WriteTableMarkdown(p.report / "table.md", f, simulated, rows, notes, !plotted.empty());
  nlohmann::json j = {{"setups", DemoTableJson(rows)},
                      {"jobs", f.jobs},
                      {"notes", notes},
                      {"sequence", simulated ? SequenceJson(SequenceArgs(f, p.seq))
                                             : nlohmann::json{{"dataset", f.dataset}}},
                      {"ground_truth", p.gt_path}};
  if (!plotted.empty()) {
    eval::WriteComparisonSvg((p.report / "trajectories.svg").string(), plotted, "time [s]");
  }
  if (simulated) ReportExampleFrame(p.seq, p.report, &j);
  WriteDemoViewReport(p.report.string(), setups, p.runs.string(), results, rows, notes, gt,
                      simulated ? (p.report / "example_frame.png").string() : "");
  const double wall_s = clock.ElapsedSeconds();
  j["wall_s"] = wall_s;
  WriteJsonFile((p.report / "table.json").string(), j);

  std::printf("\n%s\n%s\n", table.c_str(), notes.c_str());
  std::printf("report in %s (index.html, table.md, table.json, trajectories.svg%s); %.0f s\n",
              p.report.string().c_str(), simulated ? ", example_frame.png" : "", wall_s);
  bool complete = true;
  for (const StabilityResult& r : results) complete = complete && r.complete;
  if (!complete) {
    std::printf("interrupted: run the same command with --resume to continue\n");
    return 130;
  }
  return 0;
}

int RunDemo(DemoFlags f) {
  Stopwatch clock;
  const StabilityOptions stability = DemoStability(&f);
  const bool simulated = f.dataset.empty();
  if (!simulated && !f.calib.empty() && !fs::exists(f.calib))
    throw InputError(f.calib, 0, "calibration file not found");
  const std::vector<DemoSetup> setups = ChooseSetups(f, simulated);
  RunConfig base = f.input->Config("");
  base.input.dataset = f.dataset;
  base.input.calibration = f.calib;

  const fs::path out(f.plan.empty() ? f.out : f.plan);
  DemoPaths p;
  p.report = out / "report";
  p.runs = out / "runs";
  std::error_code ec;
  fs::create_directories(p.report, ec);
  if (ec) throw InputError(out.string(), 0, "cannot create output folder (" + ec.message() + ")");

  p.gt_path = f.gt;
  if (simulated) {
    p.seq = EnsureSequence(f, out);
    // Both sequences share the motion and the frame times: one ground truth for every setup.
    p.gt_path = (p.seq / "gs" / "groundtruth.txt").string();
  }
  std::optional<eval::TrajectoryInput> gt;
  if (!p.gt_path.empty()) gt = LoadGroundTruth(p.gt_path);
  if (!simulated) WarnIfNoReadout(base.input, setups);

  if (!f.plan.empty()) return PlanDemo(f, setups, base, p.seq, p.gt_path, stability);
  if (!f.resume) fs::remove_all(p.runs, ec);
  const std::vector<StabilityResult> results = RunDemoExperiments(
      DemoExperiments(f, setups, base, p.seq, gt, p.runs, stability), stability, f.jobs);
  return WriteDemoReport(f, p, setups, results, gt, stability, clock);
}

}  // namespace

void AddDemoCommand(CLI::App& app, Action* action) {
  auto f = std::make_shared<DemoFlags>();
  CLI::App* sub = app.add_subcommand(
      "demo", "GS vs RS vs RS-handled on a simulated sequence (or yours): one table and a report");
  sub->add_option("--out", f->out, "Output folder (cache/, runs/, report/)")->capture_default_str();
  sub->add_option("--preset", f->preset, "Motion of the simulated sequence (as for simulate)")
      ->capture_default_str();
  sub->add_option("--frames", f->frames, "Frames of the simulated sequence")->capture_default_str();
  sub->add_option("--sequence-seed", f->sequence_seed, "Seed of the simulated scene and motion")
      ->capture_default_str();
  sub->add_option("--texture", f->texture,
                  "Textures of the simulated sequence: natural or procedural (as for simulate)")
      ->capture_default_str()
      ->check(CLI::IsMember({"natural", "procedural"}));
  sub->add_option("--sim-readout", f->readout_s,
                  "Rolling-shutter readout of the simulated sequence (s)")
      ->capture_default_str();
  sub->add_option("--successes", f->successes, "Successful runs per setup (stability)")
      ->capture_default_str();
  sub->add_option("--max-runs", f->max_runs, "At most this many runs per setup")
      ->capture_default_str();
  sub->add_flag("--full", f->full,
                "The full stability experiment: " + std::to_string(kFullSuccesses) +
                    " successes, at most " + std::to_string(kFullMaxRuns) + " runs per setup");
  sub->add_option("--jobs", f->jobs, "Runs at once")->capture_default_str();
  sub->add_option("--dataset", f->dataset,
                  "Your own sequence instead of the simulated one (rolling-shutter setups)");
  sub->add_option("--calib", f->calib, "Calibration of --dataset; default: the dataset's own");
  sub->add_option("--gt", f->gt, "Ground truth of --dataset (TUM, KITTI or EuRoC csv)");
  f->input = std::make_shared<OptionFlags>(
      sub, std::vector<std::string>{},
      std::vector<std::string>{"--readout", "--start", "--max-frames", "--allow-missing-tail"});
  sub->add_option("--setups", f->setups, "Only these setups (e.g. RS/off RS/rectify)")
      ->delimiter(',');
  sub->add_flag("--resume", f->resume,
                "Continue the runs in --out (after Ctrl-C) instead of starting them afresh");
  sub->add_option("--plan", f->plan,
                  "Plan the runs as jobs for GNU parallel or Slurm into this folder instead "
                  "(collect: rsslam stability --collect; docs/scale-out.md)");
  sub->callback([f, action] { *action = [f] { return RunDemo(*f); }; });
}

}  // namespace rsslam::app

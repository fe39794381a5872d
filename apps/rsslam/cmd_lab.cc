// rsslam lab: experiments, not the product. `lab oracle` runs the system on a simulator dataset
// with the truth put into one place of the loop (experiments/oracle_hooks.h) and writes, besides
// the run's files, oracle_depth.csv: every keyframe's depth error against the truth when it was
// made and when it was replaced (docs/experiments.md has what these experiments found).
#include <fstream>
#include <iostream>
#include <memory>

#include "commands.h"
#include "interrupt.h"
#include "option_table.h"
#include "rsslam/experiments/oracle_hooks.h"
#include "rsslam/experiments/sim_truth.h"
#include "rsslam/util/error.h"
#include "run_pipeline.h"

namespace rsslam::app {
namespace {

struct OracleFlags {
  std::shared_ptr<OptionFlags> options;
  std::string config, out, truth;
  experiments::OracleOptions oracle;
  bool quiet = false;
};

void WriteDepthRecords(const std::vector<experiments::DepthRecord>& records,
                       const std::string& path) {
  std::ofstream csv(path);
  csv << "keyframe,t_s,final,points,scale,median_abs_log,p90_abs_log,mean_log,slope_x,slope_y\n";
  for (const experiments::DepthRecord& r : records) {
    const experiments::TrueDepthError& e = r.error;
    csv << r.keyframe_id << ',' << r.t_s << ',' << (r.final ? 1 : 0) << ',' << e.points << ','
        << e.scale << ',' << e.median_abs << ',' << e.p90_abs << ',' << e.mean << ',' << e.slope_x
        << ',' << e.slope_y << '\n';
  }
  if (!csv) throw InputError(path, 0, "cannot write file");
}

int RunOracle(const OracleFlags& f) {
  RunRequest request;
  request.config = f.options->Config(f.config);
  if (request.config.input.dataset.empty()) request.config.input.dataset = f.truth + "/rs";
  request.out_dir = f.out;
  request.quiet = f.quiet;
  experiments::SimulatorTruth truth;
  truth.z_at = experiments::DepthSource(f.truth + "/gs");
  truth.gs_image_at = experiments::ImageSource(f.truth + "/gs");
  truth.T_w_c_at = experiments::MotionSource(f.truth + "/rs/groundtruth_dense.txt");
  const experiments::OracleOptions oracle = f.oracle;
  request.make_hooks = [truth, oracle](const system::SystemOptions& options) {
    return std::make_unique<experiments::OracleHooks>(options, truth, oracle);
  };
  const std::string csv = f.out + "/oracle_depth.csv";
  request.after_run = [csv](system::ExperimentHooks* hooks) {
    WriteDepthRecords(static_cast<experiments::OracleHooks*>(hooks)->records(), csv);
  };
  const RunOutcome out = RunOnDataset(request, InterruptFlag());
  std::cout << "frames " << out.stats.frames << "  lost " << out.stats.lost << "\noutputs in "
            << f.out << " (with oracle_depth.csv)\n";
  if (!out.error.empty()) {
    std::cerr << "rsslam: error: " << out.error << "\n";
    return 2;
  }
  return out.interrupted ? 130 : 0;
}

}  // namespace

void AddLabCommand(CLI::App& app, Action* action) {
  CLI::App* lab = app.add_subcommand("lab", "Experiments (not the product): oracle runs");
  lab->require_subcommand(1);
  auto f = std::make_shared<OracleFlags>();
  CLI::App* sub = lab->add_subcommand(
      "oracle", "Run with the simulator's truth in one place of the loop at a time");
  f->options = std::make_shared<OptionFlags>(sub);
  sub->add_option("--truth", f->truth,
                  "Simulator dataset (SEQ with gs/ and rs/, from `simulate --write-depth`); "
                  "--dataset defaults to SEQ/rs")
      ->required();
  sub->add_option("--config", f->config, "Options from a YAML file or a run's summary.json");
  sub->add_option("--out", f->out, "Output folder")->required();
  experiments::OracleOptions& o = f->oracle;
  sub->add_flag("--keyframe-depth", o.keyframe_depth, "New keyframes' depth := the truth");
  sub->add_flag("--depth-always", o.depth_after_updates, "... and after every depth update");
  sub->add_option("--depth-until", o.depth_until_s, "... for keyframes made up to this time (s)");
  sub->add_option("--depth-points", o.depth_points,
                  "... only around this many well-spread estimates of a new keyframe");
  sub->add_flag("--depth-points-correct-all", o.depth_points_correct_all,
                "... and every estimate corrected by the truth there, interpolated");
  sub->add_flag("--keyframe-image", o.keyframe_image, "New keyframes' image := global shutter");
  sub->add_flag("--keyframe-motion", o.keyframe_motion,
                "Aware: new keyframes rectified with the true row poses and depth");
  sub->add_flag("--velocity", o.velocity, "Aware: the velocity held at the true one");
  sub->add_flag("--known-motion", o.known_motion,
                "Rectify modes: frames rectified with the true motion");
  sub->add_option("--plane-depth", o.plane_depth_m, "... its plane depth (m)")
      ->capture_default_str();
  sub->add_flag("--known-depth", o.known_depth, "... with the true depth at every grid node");
  sub->add_flag("--every-row", o.every_row, "... each row's pose from the truth itself");
  sub->add_flag("--quiet", f->quiet, "No progress output");
  sub->callback([f, action] { *action = [f] { return RunOracle(*f); }; });
}

}  // namespace rsslam::app

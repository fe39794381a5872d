// rsslam run: SLAM on a dataset, writing trajectory.txt, keyframes.txt, pointcloud.ply and
// summary.json into --out.
#include <atomic>
#include <csignal>
#include <iostream>

#include "commands.h"
#include "run_pipeline.h"
#include "rsslam/util/error.h"

namespace rsslam::app {
namespace {

// Ctrl-C: the only process-wide state, because a signal handler can reach nothing else. The run
// loop polls it between frames, finishes the frame, writes every output and exits 130.
std::atomic<bool> g_interrupt{false};
extern "C" void OnSigint(int) { g_interrupt.store(true); }

struct RunFlags {
  RunRequest request;
  std::string rolling_shutter = "off";
  std::string rs_motion = "keyframe";
  int rs_iterations = 1;
  double readout_s = -1.0;
  uint64_t seed = 0;
  bool deterministic = false;
  bool affine = false;
  int64_t start = 0;
  int64_t max_frames = -1;
};

}  // namespace

void AddRunCommand(CLI::App& app, Action* action) {
  auto flags = std::make_shared<RunFlags>();
  CLI::App* sub = app.add_subcommand("run", "Run SLAM on a dataset");
  sub->add_option("--dataset", flags->request.dataset,
                  "Dataset folder or video (image folder + times.txt, TUM monoVO, TUM RGB-D, "
                  "EuRoC/ASL, simulator output)")
      ->required();
  sub->add_option("--calib", flags->request.calibration,
                  "Calibration file (camera.txt, Kalibr, OpenCV, EuRoC sensor.yaml or rsslam "
                  "YAML); default: the dataset's own");
  sub->add_option("--out", flags->request.out_dir, "Output folder")->required();
  sub->add_option("--seed", flags->seed, "Seed of the random initial depth")->capture_default_str();
  sub->add_flag("--deterministic", flags->deterministic,
                "Synchronous run, bit-reproducible for a seed (the default runner)");
  sub->add_option("--rolling-shutter", flags->rolling_shutter,
                  "off | rectify-rotation | rectify")
      ->capture_default_str();
  sub->add_option("--rs-motion", flags->rs_motion, "keyframe | velocity")->capture_default_str();
  sub->add_option("--rs-iterations", flags->rs_iterations,
                  "Extra rectify-and-track passes with the tracked pose")
      ->capture_default_str();
  sub->add_option("--readout", flags->readout_s,
                  "Readout time of the whole frame in seconds (overrides the calibration)");
  sub->add_option("--rs-known-motion", flags->request.known_motion,
                  "Experiments: rectify with the motion of this TUM trajectory (e.g. the "
                  "simulator's groundtruth_dense.txt) instead of the prediction");
  sub->add_option("--rs-plane-depth", flags->request.known_motion_plane_depth,
                  "Plane depth of the translation model with --rs-known-motion, in that "
                  "trajectory's units")
      ->capture_default_str();
  sub->add_flag("--affine", flags->affine, "Estimate affine brightness changes while tracking");
  sub->add_option("--start", flags->start, "First frame (listing position)")->capture_default_str();
  sub->add_option("--max-frames", flags->max_frames, "At most this many frames (-1: all)")
      ->capture_default_str();
  sub->add_flag("--quiet", flags->request.quiet, "No progress output");
  sub->add_flag("--allow-missing-tail", flags->request.dataset_options.allow_missing_tail,
                "End the sequence at the first missing listed image when all later ones are "
                "missing too (a cut-down copy of a longer sequence)");
  sub->callback([flags, action] {
    *action = [flags] {
      system::SystemOptions options;
      options.seed = flags->seed;
      options.rolling_shutter.mode = system::ParseRollingShutterMode(flags->rolling_shutter);
      options.rolling_shutter.motion = system::ParseRsMotionSource(flags->rs_motion);
      options.rolling_shutter.extra_iterations = flags->rs_iterations;
      options.tracking.estimate_affine = flags->affine;
      RunRequest request = flags->request;
      request.dataset_options.selection.start_index = flags->start;
      request.dataset_options.selection.max_frames = flags->max_frames;
      if (flags->readout_s >= 0.0) request.readout_s = flags->readout_s;
      else if (flags->readout_s != -1.0)
        throw InputError("", 0, "--readout must be >= 0 seconds");
      std::signal(SIGINT, OnSigint);
      const RunOutcome out = RunOnDataset(request, options, &g_interrupt);
      const auto& s = out.stats;
      std::cout << "frames " << s.frames << "  tracked " << s.tracked << "  lost " << s.lost
                << "  relocalised " << s.relocalised << "  keyframes " << s.keyframes << "  "
                << out.frames_per_s << " frames/s\n"
                << "outputs in " << request.out_dir << "\n";
      if (!out.error.empty()) {
        std::cerr << "rsslam: error: " << out.error << " (outputs of the frames before it were written)\n";
        return 2;
      }
      return out.interrupted ? 130 : 0;
    };
  });
}

}  // namespace rsslam::app

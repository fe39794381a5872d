// rsslam run: SLAM on a dataset, writing trajectory.txt, keyframes.txt, pointcloud.ply and
// summary.json into --out (and, for a rolling-shutter camera, rs_frame_*: rs_frame_keeper.h);
// with --view the report OUT/report/ (view_report.h).
#include <atomic>
#include <csignal>
#include <iostream>

#include "commands.h"
#include "interrupt.h"
#include "report_pages.h"
#include "rsslam/util/error.h"
#include "run_pipeline.h"
#include "system_flags.h"

namespace rsslam::app {
namespace {

struct RunFlags {
  RunRequest request;
  SystemFlags system;
  DatasetFlags data;
  uint64_t seed = 0;
  bool deterministic = false;
  std::string runner = "sync";  // sync | threaded
  int mapping_lag = system::RunnerOptions{}.max_mapping_lag_frames;
  int mapping_queue = system::RunnerOptions{}.mapping_queue_frames;
  bool view = false;  // write OUT/report/ (rsslam view) at the end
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
                "Synchronous run, bit-reproducible for a seed (overrides --runner)");
  sub->add_option("--runner", flags->runner,
                  "sync (every stage in order in one thread, bit-reproducible) | threaded "
                  "(tracking, mapping and graph optimisation in three threads)")
      ->capture_default_str();
  sub->add_option("--mapping-lag", flags->mapping_lag,
                  "Threaded: tracked frames tracking may run ahead of mapping (0: lockstep, -1: "
                  "unbounded, old depth updates dropped)")
      ->capture_default_str();
  sub->add_option("--mapping-queue", flags->mapping_queue,
                  "Threaded: tracked frames the mapping queue holds (when full, the oldest depth "
                  "update makes room)")
      ->capture_default_str();
  AddSystemFlags(sub, &flags->system);
  AddDatasetFlags(sub, &flags->data, &flags->request);
  sub->add_option("--rs-known-motion", flags->request.known_motion,
                  "Experiments: rectify with the motion of this TUM trajectory (e.g. the "
                  "simulator's groundtruth_dense.txt) instead of the prediction");
  sub->add_option("--rs-plane-depth", flags->request.known_motion_plane_depth,
                  "Plane depth of the translation model with --rs-known-motion, in that "
                  "trajectory's units")
      ->capture_default_str();
  sub->add_flag("--rs-known-motion-every-row", flags->request.known_motion_every_row,
                "Experiments: with --rs-known-motion, each row's pose from the trajectory "
                "(default: the straight line between the first and the last row's poses)");
  sub->add_option("--rs-known-depth", flags->request.known_depth,
                  "Experiments: with --rs-known-motion, the translation model's depth from this "
                  "simulator folder's depth/ (e.g. SEQ/gs after `simulate --write-depth`; "
                  "metres, so the trajectory must be the simulator's)");
  sub->add_option("--rs-oracle-truth", flags->request.oracle_truth,
                  "Experiments: the simulator dataset (SEQ with gs/ and rs/, `simulate "
                  "--write-depth`) whose ground truth the --rs-oracle-* flags put into the loop "
                  "(synchronous runner)");
  sub->add_flag("--rs-oracle-keyframe-depth", flags->request.oracle_keyframe_depth,
                "Experiments: new keyframes' inverse depth := the true one, scaled to the "
                "estimate's median");
  sub->add_flag("--rs-oracle-depth-always", flags->request.oracle_depth_after_updates,
                "Experiments: as --rs-oracle-keyframe-depth, and again after every depth update");
  sub->add_option("--rs-oracle-depth-until", flags->request.oracle_depth_until_s,
                  "Experiments: the oracle depth only for keyframes made up to this time (s)");
  sub->add_flag("--rs-oracle-keyframe-image", flags->request.oracle_keyframe_image,
                "Experiments: new keyframes' image := the global-shutter image at their time");
  sub->add_flag("--rs-oracle-keyframe-motion", flags->request.oracle_keyframe_motion,
                "Experiments, aware mode: new keyframes rectified with the true motion and depth");
  sub->add_flag("--rs-oracle-velocity", flags->request.oracle_velocity,
                "Experiments, aware mode: the velocity := the true one over the readout, held "
                "while the pose is tracked (then rectification and the depth update use it)");
  sub->add_flag("--quiet", flags->request.quiet, "No progress output");
  sub->add_flag("--view", flags->view,
                "At the end, write the interactive report OUT/report/index.html (rsslam view), "
                "with the dataset's ground truth when it has one");
  sub->callback([flags, action] {
    *action = [flags] {
      system::SystemOptions options = ToSystemOptions(flags->system, flags->seed);
      options.runner.mode = flags->deterministic ? system::RunnerMode::kSynchronous
                                                 : system::ParseRunnerMode(flags->runner);
      options.runner.max_mapping_lag_frames = flags->mapping_lag;
      options.runner.mapping_queue_frames = flags->mapping_queue;
      RunRequest request = flags->request;
      ApplyDatasetFlags(flags->data, &request);
      std::atomic<bool>* interrupt = InterruptFlag();
      const RunOutcome out = RunOnDataset(request, options, interrupt);
      const auto& s = out.stats;
      std::cout << "frames " << s.frames << "  tracked " << s.tracked << "  lost " << s.lost
                << "  relocalised " << s.relocalised << "  keyframes " << s.keyframes << "  "
                << out.frames_per_s << " frames/s\n"
                << "outputs in " << request.out_dir << "\n";
      if (flags->view) std::cout << "report: " << WriteRunViewReport(request) << "\n";
      if (!out.error.empty()) {
        std::cerr << "rsslam: error: " << out.error
                  << " (outputs of the frames before it were written)\n";
        return 2;
      }
      return out.interrupted ? 130 : 0;
    };
  });
}

}  // namespace rsslam::app

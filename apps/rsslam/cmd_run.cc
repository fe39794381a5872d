// rsslam run: SLAM on a dataset, writing trajectory.txt, frames.csv, keyframes.txt,
// pointcloud.ply and summary.json into --out (and, for a rolling-shutter camera, rs_frame_*:
// rs_frame_keeper.h); with --view the report OUT/report/ (view_report.h).
#include <iostream>
#include <memory>

#include "commands.h"
#include "interrupt.h"
#include "option_table.h"
#include "report_pages.h"
#include "rsslam/util/error.h"
#include "run_pipeline.h"

namespace rsslam::app {
namespace {

struct RunFlags {
  std::unique_ptr<OptionFlags> options;
  std::string config, out;
  bool quiet = false;
  bool view = false;  // write OUT/report/ (rsslam view) at the end
};

const char* kRunFooter = R"(Frames: --start N begins at the N-th frame of the listing (0 = the first); frames keep
that listing index in frames.csv. Times are the first row's exposure, in seconds.
Outputs in --out (every column and field: docs/outputs.md):
  trajectory.txt  TUM "t tx ty tz qx qy qz qw": every tracked frame, camera-to-world
  frames.csv      one row per input frame: index (the dataset's), t_s, state (initialised |
                  tracked | relocalised | lost | unreadable), keyframe_id, new_keyframe,
                  good_fraction, final_cost, residual_to_contrast, v_x v_y v_z w_x w_y w_z
                  (aware mode's velocity over the readout), loss_reason
  keyframes.txt   TUM: the keyframes' poses after the final pose-graph solve
  pointcloud.ply  the keyframes' semi-dense points (binary PLY)
  rs_frame_*      rolling shutter: one frame raw and rectified, for the report
  summary.json    counts (frames, tracked, lost, relocalised, keyframes, ...), timing_s,
                  camera (model, distortion, output, readout_s and readout_source), and
                  "options": a config that repeats the run (--config)
Every option, the tuning ones included, can be set in a --config file (YAML or JSON).)";

}  // namespace

void AddRunCommand(CLI::App& app, Action* action) {
  auto flags = std::make_shared<RunFlags>();
  CLI::App* sub = app.add_subcommand("run", "Run SLAM on a dataset");
  flags->options = std::make_unique<OptionFlags>(sub);
  sub->add_option("--config", flags->config,
                  "Options from a YAML file or a run's summary.json (flags given override it)");
  sub->add_option("--out", flags->out, "Output folder")->required();
  sub->add_flag("--quiet", flags->quiet, "No progress output (warnings are still printed)");
  sub->add_flag("--view", flags->view,
                "At the end, write the interactive report OUT/report/index.html (rsslam view), "
                "with the dataset's ground truth when it has one");
  sub->footer(kRunFooter);
  sub->callback([flags, action] {
    *action = [flags] {
      RunRequest request;
      request.config = flags->options->Config(flags->config);
      if (request.config.input.dataset.empty())
        throw InputError("", 0, "--dataset is required (or input.dataset in --config)");
      request.out_dir = flags->out;
      request.quiet = flags->quiet;
      const RunOutcome out = RunOnDataset(request, InterruptFlag());
      const auto& s = out.stats;
      std::cout << "frames " << s.frames << "  tracked " << s.tracked << "  lost " << s.lost
                << "  relocalised " << s.relocalised << "  keyframes " << s.keyframes << "  "
                << out.frames_per_s << " frames/s\n"
                << "outputs in " << request.out_dir << "\n";
      if (flags->view) {
        const std::string index = WriteRunViewReport(request);
        std::cout << "report: " << index << "\n";
      }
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

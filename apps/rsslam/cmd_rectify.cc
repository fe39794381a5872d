// rsslam rectify: writes the rolling-shutter-rectified images of a dataset, given the camera's
// trajectory (ground truth or an estimate from `rsslam run`). Every frame is undistorted and its
// rows re-projected into the camera at the frame's first-row time (thesis eqs. 3.2 / 3.5) with the
// motion the trajectory gives over the readout (rs/trajectory_motion.h).
//
// The output is a dataset of its own, in the simulator's layout (a global-shutter camera now):
//   images/NNNNNN.png   rectified frames (pixels that see nothing of the input are 0)
//   times.txt           "index timestamp_s" (first-row time, as the input)
//   camera.yaml         the undistorted pinhole camera, no rolling-shutter block
// Frames the trajectory does not cover (before its first pose, after its last, or in a gap of it
// — a lost stretch of an estimate) are left out and counted.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "commands.h"
#include "rsslam/image/image_io.h"
#include "rsslam/io/trajectory_io.h"
#include "rsslam/rs/rectifier.h"
#include "rsslam/rs/trajectory_motion.h"
#include "rsslam/util/error.h"
#include "rsslam/util/progress.h"
#include "option_table.h"
#include "run_pipeline.h"

namespace fs = std::filesystem;

namespace rsslam::app {
namespace {

struct RectifyFlags {
  // --dataset, --calib, --readout, --start, --max-frames, --allow-missing-tail
  std::shared_ptr<OptionFlags> input;
  std::string trajectory, out, model = "full";
  double plane_depth = 2.0;
  bool quiet = false;
};

std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.9g", v);
  return buf;
}

// True when the trajectory has a pose at or before t_first and the samples around
// [t_first, t_last] are at most `max_gap_s` apart; past the last pose the motion is extrapolated
// by at most `max_gap_s` (a trajectory with one pose per frame ends at the last frame's first row).
bool Covered(const Trajectory& traj, double t_first, double t_last, double max_gap_s) {
  auto first_after = [&](double t) {
    return std::upper_bound(traj.begin(), traj.end(), t,
                            [](double v, const StampedPose& p) { return v < p.t; });
  };
  const auto a = first_after(t_first + 1e-9);  // the pose at t_first counts as "before"
  if (a == traj.begin()) return false;
  const double before_t = std::prev(a)->t;
  const auto b = std::lower_bound(traj.begin(), traj.end(), t_last - 1e-9,
                                  [](const StampedPose& p, double v) { return p.t < v; });
  const double after_t = b == traj.end() ? t_last : b->t;
  return after_t - before_t <= max_gap_s;
}

int RunRectify(const RectifyFlags& f) {
  rs::RectifyModel model;
  if (f.model == "rotation") {
    model = rs::RectifyModel::kRotation;
  } else if (f.model == "full") {
    model = rs::RectifyModel::kRotationTranslation;
  } else {
    throw InputError("", 0, "--model: expected rotation or full, found '" + f.model + "'");
  }
  if (!(f.plane_depth > 0) || !std::isfinite(f.plane_depth))
    throw InputError("", 0, "--plane-depth: expected a positive depth, got " + Num(f.plane_depth));

  const InputOptions input = f.input->Config("").input;
  if (input.dataset.empty()) throw InputError("", 0, "--dataset is required");
  Dataset dataset = OpenDataset(input.dataset, ToDatasetOptions(input));
  const Calibration calib = LoadRunCalibration(input, dataset);
  RollingShutterTiming timing = calib.rolling_shutter;
  if (input.readout_s >= 0) timing.readout_s = input.readout_s;
  const Trajectory traj = ReadTumTrajectory(f.trajectory).poses;
  if (traj.size() < 2) throw InputError(f.trajectory, 0, "expected at least two poses");
  // A gap is a missing stretch longer than three typical sample intervals.
  std::vector<double> steps;
  for (size_t i = 1; i < traj.size(); ++i) steps.push_back(traj[i].t - traj[i - 1].t);
  std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
  const double max_gap_s = 3.0 * steps[steps.size() / 2] + timing.readout_s;

  rs::RectifierOptions ro;
  ro.model = model;
  ro.plane_depth = f.plane_depth;
  ro.Check();

  const fs::path out(f.out);
  std::error_code ec;
  fs::create_directories(out / "images", ec);
  if (ec) throw InputError((out / "images").string(), 0, "cannot create folder: " + ec.message());
  std::ofstream times(out / "times.txt");
  if (!times) throw InputError((out / "times.txt").string(), 0, "cannot write file");

  const Undistorter undistorter = calib.MakeUndistorter();
  const PinholeCamera& cam = calib.output;
  const auto total = dataset.frames->frame_count();
  Progress progress("frames", total ? static_cast<long>(*total) : 0,
                    f.quiet ? Progress::Mode::kQuiet : Progress::Mode::kAuto);
  DatasetFrame frame;
  ImageF undistorted, rectified;
  std::vector<uint8_t> valid;
  int64_t written = 0, uncovered = 0, seen = 0;
  char name[32], line[64];
  while (dataset.frames->Next(&frame)) {
    ++seen;
    const ImageF* image = &frame.image;
    if (!undistorter.is_identity()) {
      undistorter.Undistort(frame.image, &undistorted);
      image = &undistorted;
    }
    if (image->width() != cam.width || image->height() != cam.height) {
      throw InputError(frame.path, 0,
                       "image size differs from the calibration's (" + std::to_string(cam.width) +
                           "x" + std::to_string(cam.height) + ")");
    }
    const double t_last = frame.t_s + timing.readout_s;
    if (!Covered(traj, frame.t_s, t_last, max_gap_s)) {
      ++uncovered;
      progress.Update(seen, "not covered");
      continue;
    }
    const rs::IntraFrameMotion motion =
        timing.readout_s > 0 ? rs::MotionFromTrajectory(traj, frame.t_s, t_last)
                             : rs::IntraFrameMotion::Static(rs::PoseAt(traj, frame.t_s));
    const rs::RowWarp warp(cam, timing, motion, frame.t_s, ro);
    rs::RectifyImage(*image, warp, &rectified, &valid);
    for (int y = 0; y < rectified.height(); ++y) {
      float* row = rectified.row(y);
      const uint8_t* v = valid.data() + static_cast<size_t>(y) * rectified.width();
      for (int x = 0; x < rectified.width(); ++x) {
        if (!v[x]) row[x] = 0.0f;
      }
    }
    std::snprintf(name, sizeof(name), "%06lld.png", static_cast<long long>(written));
    SaveImagePng8(rectified, (out / "images" / name).string());
    std::snprintf(line, sizeof(line), "%lld %.9f\n", static_cast<long long>(written), frame.t_s);
    times << line;
    ++written;
    progress.Update(seen, "");
  }
  progress.Finish("done");
  if (!times) throw InputError((out / "times.txt").string(), 0, "cannot write file");

  std::ofstream yaml(out / "camera.yaml");
  yaml << "# rsslam camera calibration (rolling shutter rectified by rsslam rectify)\n"
       << "camera:\n"
       << "  model: pinhole\n"
       << "  width: " << cam.width << "\n"
       << "  height: " << cam.height << "\n"
       << "  intrinsics: [" << Num(cam.fx) << ", " << Num(cam.fy) << ", " << Num(cam.cx) << ", "
       << Num(cam.cy) << "]\n"
       << "  distortion: []\n";
  if (!yaml) throw InputError((out / "camera.yaml").string(), 0, "cannot write file");
  std::cout << "frames " << seen << "  rectified " << written << "  not covered by the trajectory "
            << uncovered << "\noutputs in " << f.out << "\n";
  return written > 0 ? 0 : 1;
}

}  // namespace

void AddRectifyCommand(CLI::App& app, Action* action) {
  auto flags = std::make_shared<RectifyFlags>();
  CLI::App* sub = app.add_subcommand(
      "rectify", "Write rolling-shutter-rectified images of a dataset, given its trajectory");
  flags->input = std::make_shared<OptionFlags>(
      sub, std::vector<std::string>{},
      std::vector<std::string>{"--dataset", "--calib", "--readout", "--start", "--max-frames",
                               "--allow-missing-tail"});
  sub->add_option("--trajectory", flags->trajectory,
                  "TUM trajectory (camera-to-world, first-row times): ground truth or "
                  "`rsslam run`'s trajectory.txt")
      ->required();
  sub->add_option("--out", flags->out, "Output folder (images/, times.txt, camera.yaml)")
      ->required();
  sub->add_option("--model", flags->model,
                  "rotation (eq. 3.2) | full (rotation + plane-induced translation, eq. 3.5)")
      ->capture_default_str();
  sub->add_option("--plane-depth", flags->plane_depth,
                  "Depth of the fronto-parallel plane the full model assumes, in the "
                  "trajectory's units")
      ->capture_default_str();
  sub->add_flag("--quiet", flags->quiet, "No progress output");
  sub->callback([flags, action] { *action = [flags] { return RunRectify(*flags); }; });
}

}  // namespace rsslam::app

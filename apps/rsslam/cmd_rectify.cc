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
#include "option_table.h"
#include "rsslam/image/image_io.h"
#include "rsslam/io/trajectory_io.h"
#include "rsslam/rs/rectifier.h"
#include "rsslam/rs/trajectory_motion.h"
#include "rsslam/util/error.h"
#include "rsslam/util/progress.h"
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

rs::RectifierOptions RectifierOptionsOf(const RectifyFlags& f) {
  rs::RectifierOptions ro;
  if (f.model == "rotation") {
    ro.model = rs::RectifyModel::kRotation;
  } else if (f.model == "full") {
    ro.model = rs::RectifyModel::kRotationTranslation;
  } else {
    throw InputError("", 0, "--model: expected rotation or full, found '" + f.model + "'");
  }
  if (!(f.plane_depth > 0) || !std::isfinite(f.plane_depth))
    throw InputError("", 0, "--plane-depth: expected a positive depth, got " + Num(f.plane_depth));
  ro.plane_depth = f.plane_depth;
  ro.Check();
  return ro;
}

// A gap is a missing stretch longer than three typical sample intervals.
double MaxGapS(const Trajectory& traj, double readout_s) {
  std::vector<double> steps;
  for (size_t i = 1; i < traj.size(); ++i) steps.push_back(traj[i].t - traj[i - 1].t);
  std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
  return 3.0 * steps[steps.size() / 2] + readout_s;
}

// The output dataset as it is written: images/NNNNNN.png and times.txt, then camera.yaml.
class RectifiedDataset {
 public:
  explicit RectifiedDataset(const fs::path& out) : out_(out) {
    std::error_code ec;
    fs::create_directories(out_ / "images", ec);
    if (ec)
      throw InputError((out_ / "images").string(), 0, "cannot create folder: " + ec.message());
    times_.open(out_ / "times.txt");
    if (!times_) throw InputError((out_ / "times.txt").string(), 0, "cannot write file");
  }

  void Add(const ImageF& rectified, double t_s) {
    char name[32], line[64];
    std::snprintf(name, sizeof(name), "%06lld.png", static_cast<long long>(written_));
    SaveImagePng8(rectified, (out_ / "images" / name).string());
    std::snprintf(line, sizeof(line), "%lld %.9f\n", static_cast<long long>(written_), t_s);
    times_ << line;
    ++written_;
  }

  void Finish(const PinholeCamera& cam) {
    if (!times_) throw InputError((out_ / "times.txt").string(), 0, "cannot write file");
    std::ofstream yaml(out_ / "camera.yaml");
    yaml << "# rsslam camera calibration (rolling shutter rectified by rsslam rectify)\n"
         << "camera:\n"
         << "  model: pinhole\n"
         << "  width: " << cam.width << "\n"
         << "  height: " << cam.height << "\n"
         << "  intrinsics: [" << Num(cam.fx) << ", " << Num(cam.fy) << ", " << Num(cam.cx) << ", "
         << Num(cam.cy) << "]\n"
         << "  distortion: []\n";
    if (!yaml) throw InputError((out_ / "camera.yaml").string(), 0, "cannot write file");
  }

  int64_t written() const { return written_; }

 private:
  fs::path out_;
  std::ofstream times_;
  int64_t written_ = 0;
};

// The frame rectified with the trajectory's motion over its readout; pixels that see nothing
// of the input are 0.
void RectifyFrame(const ImageF& image, const Trajectory& traj, const PinholeCamera& cam,
                  const RollingShutterTiming& timing, double t_s, const rs::RectifierOptions& ro,
                  ImageF* rectified) {
  const double t_last = t_s + timing.readout_s;
  const rs::IntraFrameMotion motion = timing.readout_s > 0
                                          ? rs::MotionFromTrajectory(traj, t_s, t_last)
                                          : rs::IntraFrameMotion::Static(rs::PoseAt(traj, t_s));
  const rs::RowWarp warp(cam, timing, motion, t_s, ro);
  std::vector<uint8_t> valid;
  rs::RectifyImage(image, warp, rectified, &valid);
  for (int y = 0; y < rectified->height(); ++y) {
    float* row = rectified->row(y);
    const uint8_t* v = valid.data() + static_cast<size_t>(y) * rectified->width();
    for (int x = 0; x < rectified->width(); ++x) {
      if (!v[x]) row[x] = 0.0f;
    }
  }
}

int RunRectify(const RectifyFlags& f) {
  const rs::RectifierOptions ro = RectifierOptionsOf(f);
  const InputOptions input = f.input->Config("").input;
  if (input.dataset.empty()) throw InputError("", 0, "--dataset is required");
  Dataset dataset = OpenDataset(input.dataset, ToDatasetOptions(input));
  const Calibration calib = LoadRunCalibration(input, dataset);
  RollingShutterTiming timing = calib.rolling_shutter;
  if (input.readout_s >= 0) timing.readout_s = input.readout_s;
  const Trajectory traj = ReadTumTrajectory(f.trajectory).poses;
  if (traj.size() < 2) throw InputError(f.trajectory, 0, "expected at least two poses");
  const double max_gap_s = MaxGapS(traj, timing.readout_s);

  RectifiedDataset out{fs::path(f.out)};
  const Undistorter undistorter = calib.MakeUndistorter();
  const PinholeCamera& cam = calib.output;
  const auto total = dataset.frames->frame_count();
  Progress progress("frames", total ? static_cast<long>(*total) : 0,
                    f.quiet ? Progress::Mode::kQuiet : Progress::Mode::kAuto);
  DatasetFrame frame;
  ImageF undistorted, rectified;
  int64_t uncovered = 0, seen = 0;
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
    if (!Covered(traj, frame.t_s, frame.t_s + timing.readout_s, max_gap_s)) {
      ++uncovered;
      progress.Update(seen, "not covered");
      continue;
    }
    RectifyFrame(*image, traj, cam, timing, frame.t_s, ro, &rectified);
    out.Add(rectified, frame.t_s);
    progress.Update(seen, "");
  }
  progress.Finish("done");
  out.Finish(cam);
  std::cout << "frames " << seen << "  rectified " << out.written()
            << "  not covered by the trajectory " << uncovered << "\noutputs in " << f.out << "\n";
  return out.written() > 0 ? 0 : 1;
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

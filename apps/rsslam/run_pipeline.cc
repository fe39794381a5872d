#include "run_pipeline.h"

#include <cmath>
#include <cstdio>
#include <deque>
#include <fstream>
#include <functional>
#include <iostream>
#include <sstream>
#include <utility>
#include <vector>

#include "rsslam/image/image_io.h"
#include "rsslam/io/dataset_calibration.h"
#include "rsslam/io/trajectory_io.h"
#include "rsslam/rs/trajectory_motion.h"
#include "rsslam/system/bootstrap_replay.h"
#include "rsslam/system/run_outputs.h"
#include "rsslam/util/error.h"
#include "rsslam/util/progress.h"
#include "rsslam/util/timer.h"

namespace rsslam::app {

Calibration LoadRunCalibration(const RunRequest& request, const Dataset& dataset) {
  const DatasetCalibration c = ResolveDatasetCalibration(dataset, request.calibration);
  if (!c.note.empty()) std::fprintf(stderr, "%s\n", c.note.c_str());
  return c.calibration;
}

std::string ZeroReadoutWarning(system::RollingShutterMode mode, double readout_s,
                               const std::string& calibration_path) {
  if (mode == system::RollingShutterMode::kOff || readout_s > 0.0) return "";
  return "rsslam: warning: " + calibration_path +
         ": no rolling-shutter readout time (t_r = 0), so --rolling-shutter " +
         system::ToString(mode) +
         " changes nothing; pass --readout SECONDS (e.g. 0.015-0.033 for a webcam) or add a "
         "rolling_shutter block to the calibration";
}

namespace {

// The path of the file `subfolder`/NNNNNN.png of the frame at time t_s of a simulator dataset
// folder (NNNNNN the frame's index in times.txt).
std::function<std::string(double)> FramePathAt(const std::string& folder,
                                               const std::string& subfolder) {
  const std::string times_path = folder + "/times.txt";
  std::ifstream in(times_path);
  if (!in) throw InputError(times_path, 0, "cannot read the frame times");
  std::vector<std::pair<double, long long>> frames;  // (t, index)
  long long index = 0;
  double t = 0;
  int line = 0;
  for (std::string text; std::getline(in, text);) {
    ++line;
    if (text.empty() || text[0] == '#') continue;
    std::istringstream ss(text);
    if (!(ss >> index >> t)) throw InputError(times_path, line, "expected 'index time_s'");
    frames.emplace_back(t, index);
  }
  if (frames.empty()) throw InputError(times_path, 0, "expected at least one frame");
  return [folder, subfolder, frames](double t_s) {
    auto best = frames.begin();
    for (auto it = frames.begin(); it != frames.end(); ++it) {
      if (std::abs(it->first - t_s) < std::abs(best->first - t_s)) best = it;
    }
    if (std::abs(best->first - t_s) > 1e-4)
      throw InputError(folder + "/times.txt", 0, "no frame at time " + std::to_string(t_s));
    char name[32];
    std::snprintf(name, sizeof(name), "/%06lld.png", best->second);
    return folder + "/" + subfolder + name;
  };
}

// z-depth in metres of the frame at time t_s of a simulator dataset folder (depth/NNNNNN.png,
// 16-bit, 5000 = 1 m).
std::function<ImageF(double)> KnownDepthSource(const std::string& folder) {
  const auto path_at = FramePathAt(folder, "depth");
  return [path_at](double t_s) {
    const std::string path = path_at(t_s);
    const LoadedImage loaded = LoadImageGrey(path);
    if (loaded.bit_depth != 16) throw InputError(path, 0, "expected a 16-bit depth PNG");
    ImageF z = loaded.grey;
    // LoadImageGrey scales 16-bit values by 255 / 65535.
    const float to_m = static_cast<float>(65535.0 / 255.0 / 5000.0);
    for (int y = 0; y < z.height(); ++y) {
      float* row = z.row(y);
      for (int x = 0; x < z.width(); ++x) row[x] *= to_m;
    }
    return z;
  };
}

// The grey image of the frame at time t_s of a simulator dataset folder (images/NNNNNN.png).
std::function<ImageF(double)> KnownImageSource(const std::string& folder) {
  const auto path_at = FramePathAt(folder, "images");
  return [path_at](double t_s) { return LoadImageGrey(path_at(t_s)).grey; };
}

// The experiments' ground truth (RunRequest::oracle_*).
system::OracleInputs OracleFromRequest(const RunRequest& request) {
  system::OracleInputs o;
  if (!request.oracle_truth.empty()) {
    const std::string gs = request.oracle_truth + "/gs";
    o.z_at = KnownDepthSource(gs);
    o.raw_z_at = KnownDepthSource(request.oracle_truth + "/rs");
    Trajectory known = ReadTumTrajectory(request.oracle_truth + "/rs/groundtruth_dense.txt").poses;
    if (known.empty()) throw InputError(request.oracle_truth, 0, "expected a dense ground truth");
    o.T_w_c_at = [known](double t_s) { return rs::PoseAt(known, t_s); };
    if (request.oracle_keyframe_image) o.keyframe_image_at = KnownImageSource(gs);
  } else if (request.oracle_keyframe_depth || request.oracle_depth_after_updates ||
             request.oracle_keyframe_image || request.oracle_keyframe_motion ||
             request.oracle_velocity) {
    throw InputError("", 0, "the --rs-oracle-* experiments need --rs-oracle-truth SEQ");
  }
  o.keyframe_depth = request.oracle_keyframe_depth || request.oracle_depth_after_updates;
  o.depth_after_updates = request.oracle_depth_after_updates;
  o.depth_until_s = request.oracle_depth_until_s;
  o.keyframe_motion = request.oracle_keyframe_motion;
  o.velocity = request.oracle_velocity;
  o.record_depth_error = !request.oracle_truth.empty();
  return o;
}

}  // namespace

RunOutcome RunOnDataset(const RunRequest& request, system::SystemOptions options,
                        const std::atomic<bool>* stop) {
  Dataset dataset = OpenDataset(request.dataset, request.dataset_options);
  const Calibration calib = LoadRunCalibration(request, dataset);
  options.camera = calib.output;
  options.timing = calib.rolling_shutter;
  if (request.readout_s) {
    if (!(*request.readout_s >= 0.0) || *request.readout_s > 1.0)
      throw InputError("", 0, "--readout must be in [0, 1] seconds");
    options.timing.readout_s = *request.readout_s;
  }
  if (!request.quiet) {
    const std::string warning =
        ZeroReadoutWarning(options.rolling_shutter.mode, options.timing.readout_s, calib.path);
    if (!warning.empty()) std::fprintf(stderr, "%s\n", warning.c_str());
  }
  if (calib.frame_rate_hz && *calib.frame_rate_hz > 0) {
    const std::string problem = options.timing.Problem(1.0 / *calib.frame_rate_hz);
    if (!problem.empty()) throw InputError(calib.path, 0, problem);
  }
  const Undistorter undistorter = calib.MakeUndistorter();

  // The first frame is read before any output is written: an unreadable first image, or images
  // of another size than the calibration's (every later frame is checked against the first by
  // the frame source), fail like a bad calibration, with no output folder.
  DatasetFrame frame;
  bool have_frame = dataset.frames->Next(&frame);
  if (have_frame && (frame.image.width() != calib.input->width() ||
                     frame.image.height() != calib.input->height())) {
    throw InputError(frame.path, 0,
                     "expected an image of " + std::to_string(calib.input->width()) + "x" +
                         std::to_string(calib.input->height()) + " as calibrated in " + calib.path +
                         ", found " + std::to_string(frame.image.width()) + "x" +
                         std::to_string(frame.image.height()));
  }

  RunOutcome outcome;
  Stopwatch clock;
  ImageF undistorted;
  const auto Undistorted = [&](const DatasetFrame& f) -> const ImageF& {
    if (undistorter.is_identity()) return f.image;
    undistorter.Undistort(f.image, &undistorted);
    return undistorted;
  };
  // Frames read and not yet given to the run; the next one is read when this is empty.
  // ReadNext appends the dataset's next frame and says whether there was one.
  std::deque<DatasetFrame> pending;
  const auto ReadNext = [&] {
    DatasetFrame next;
    try {
      if (!dataset.frames->Next(&next)) return false;
    } catch (const InputError& e) {
      // A frame that cannot be read ends the run; everything before it is kept and written.
      outcome.error = e.what();
      return false;
    }
    pending.push_back(std::move(next));
    return true;
  };
  if (have_frame) pending.push_back(std::move(frame));

  // Two-pass bootstrap (system/bootstrap_replay.h): the first frames go to a probe and are kept;
  // the run starts from the probe's depth and takes them again before reading on. An interrupt
  // during the probe ends it; the frames read so far are still run (at most
  // BootstrapReplayOptions::frames), so no work is lost.
  std::optional<system::System::CarriedDepth> carried;
  size_t probe_frames = 0;
  if (options.bootstrap_replay.frames > 0 && !pending.empty()) {
    system::BootstrapProbe probe(options);
    while (!(stop && stop->load()) &&
           probe.Feed(pending.back().index, pending.back().t_s, Undistorted(pending.back())) &&
           ReadNext()) {
    }
    probe_frames = static_cast<size_t>(probe.frames());
    carried = probe.Result();
  }

  system::System slam(options);
  if (carried) slam.SetInitialDepth(std::move(carried->depth));
  system::RunOutputWriter writer(request.out_dir);
  slam.AddObserver(&writer);
  for (system::Observer* o : request.observers) slam.AddObserver(o);
  if (!request.known_motion.empty()) {
    if (!(request.known_motion_plane_depth > 0))
      throw InputError("", 0, "--rs-plane-depth must be a positive depth");
    Trajectory known = ReadTumTrajectory(request.known_motion).poses;
    if (known.empty()) throw InputError(request.known_motion, 0, "expected at least one pose");
    slam.SetKnownMotion([known](double t_s) { return rs::PoseAt(known, t_s); },
                        request.known_motion_plane_depth, request.known_motion_every_row);
  }
  if (!request.known_depth.empty()) {
    if (request.known_motion.empty())
      throw InputError("", 0, "--rs-known-depth needs --rs-known-motion (the same units)");
    slam.SetKnownDepth(KnownDepthSource(request.known_depth));
  }
  {
    system::OracleInputs oracle = OracleFromRequest(request);
    if (oracle.any() || oracle.record_depth_error) {
      if (slam.options().runner.mode != system::RunnerMode::kSynchronous)
        throw InputError("", 0, "the --rs-oracle-* experiments need --runner sync");
      slam.SetOracle(std::move(oracle));
    }
  }

  const auto total = dataset.frames->frame_count();
  Progress progress("frames", total ? static_cast<long>(*total) : 0,
                    request.quiet ? Progress::Mode::kQuiet : Progress::Mode::kAuto);
  int64_t done = 0;
  int64_t colour_frames = 0, wide_frames = 0;  // converted to 8-bit grey on reading
  while (!pending.empty()) {
    const bool probed = static_cast<size_t>(done) < probe_frames;
    if (!probed && stop && stop->load()) {
      outcome.interrupted = true;
      break;
    }
    const DatasetFrame f = std::move(pending.front());
    pending.pop_front();
    colour_frames += f.channels > 1;
    wide_frames += f.bit_depth > 8;
    const system::FrameResult r = slam.Feed(f.index, f.t_s, Undistorted(f));
    ++done;
    progress.Update(done, r.tracked() ? std::string("kf ") + std::to_string(r.keyframe_id)
                                      : std::string("LOST ") + r.loss_reason);
    if (pending.empty() && outcome.error.empty()) ReadNext();
  }
  if (stop && stop->load()) outcome.interrupted = true;
  slam.Finish();
  outcome.stats = slam.stats();
  outcome.wall_s = clock.ElapsedSeconds();
  outcome.frames_per_s = outcome.wall_s > 0 ? done / outcome.wall_s : 0.0;
  progress.Finish(outcome.interrupted ? "interrupted" : "done");

  nlohmann::json extra;
  extra["dataset"] = request.dataset;
  extra["dataset_layout"] = DatasetLayoutName(dataset.layout);
  extra["calibration"] = calib.path;
  extra["interrupted"] = outcome.interrupted;
  extra["read_error"] = outcome.error;
  extra["input_frames"] = {{"colour", colour_frames}, {"bit_depth_16", wide_frames}};
  extra["wall_s"] = outcome.wall_s;
  extra["frames_per_s"] = outcome.frames_per_s;
  extra["bootstrap_replay"] = {{"probe_frames", probe_frames},
                               {"seeded", carried.has_value()},
                               {"from_keyframe", carried ? carried->from_keyframe : -1},
                               {"coverage", carried ? carried->coverage : 0.0}};
  writer.WriteFinal(slam, extra);
  if (!slam.oracle_depth_records().empty()) {
    std::ofstream csv(request.out_dir + "/oracle_depth.csv");
    csv << "keyframe,t_s,final,points,scale,median_abs_log,p90_abs_log,mean_log,slope_x,slope_y\n";
    for (const system::OracleDepthRecord& r : slam.oracle_depth_records()) {
      const system::TrueDepthError& e = r.error;
      csv << r.keyframe_id << ',' << r.t_s << ',' << (r.final ? 1 : 0) << ',' << e.points << ','
          << e.scale << ',' << e.median_abs << ',' << e.p90_abs << ',' << e.mean << ',' << e.slope_x
          << ',' << e.slope_y << '\n';
    }
  }
  return outcome;
}

}  // namespace rsslam::app

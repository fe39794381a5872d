// rsslam simulate: renders one smooth motion (a preset, or a recorded trajectory with
// --trajectory, in a room built around it) through a synthetic room twice, with a global shutter
// (DIR/gs) and a rolling shutter (DIR/rs), each a dataset `rsslam run --dataset` reads with no
// other flag, and DIR/sequence.json (the motion, the similarity that placed a recorded one in
// the scene, its angular-rate statistics raw and smoothed, the textures, the path length):
//   images/000000.png …      8-bit grey
//   times.txt                "index timestamp_s" (first-row exposure time)
//   camera.yaml              the project's calibration format (rolling_shutter block in rs/ only)
//   groundtruth.txt          TUM "t tx ty tz qx qy qz qw", camera-to-world at each frame's time
//   groundtruth_dense.txt    the same at 1 kHz over the whole motion (any row's pose)
//   depth/000000.png …       with --write-depth: 16-bit z-depth, 5000 = 1 m (TUM RGB-D), 0 = none;
//                            in rs/ each row is the depth in the camera of that row's pose
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "body_to_cam.h"
#include "commands.h"
#include "rsslam/image/image_io.h"
#include "rsslam/io/trajectory_io.h"
#include "rsslam/sim/photos.h"
#include "rsslam/sim/recorded_trajectory.h"
#include "rsslam/sim/sim.h"
#include "rsslam/util/error.h"
#include "rsslam/util/timer.h"
#include "simulate.h"

namespace rsslam::app {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void BadOption(const std::string& what) { throw InputError("", 0, what); }

sim::MotionPreset ParsePreset(const std::string& s) {
  if (s == "slow") return sim::MotionPreset::kSlow;
  if (s == "medium") return sim::MotionPreset::kMedium;
  if (s == "fast") return sim::MotionPreset::kFast;
  if (s == "shake") return sim::MotionPreset::kShake;
  if (s == "loop") return sim::MotionPreset::kLoop;
  if (s == "handheld") return sim::MotionPreset::kHandheld;
  BadOption("--preset: expected slow, medium, fast, shake, loop or handheld, got '" + s + "'");
}

sim::SceneLayout ParseScene(const std::string& s) {
  if (s == "room") return sim::SceneLayout::kRoom;
  if (s == "boxes") return sim::SceneLayout::kBoxes;
  BadOption("--scene: expected room or boxes, got '" + s + "'");
}

std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.9g", v);
  return buf;
}

void CreateFolder(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw InputError(dir.string(), 0,
                     "cannot create output folder" + (ec ? " (" + ec.message() + ")" : ""));
  }
  // create_directories succeeds on an existing read-only folder: probe it.
  const fs::path probe = dir / ".rsslam_write_test";
  std::ofstream f(probe);
  if (!f) throw InputError(dir.string(), 0, "output folder is not writable");
  f.close();
  fs::remove(probe, ec);
}

std::ofstream OpenText(const fs::path& path) {
  std::ofstream f(path);
  if (!f) throw InputError(path.string(), 0, "cannot write file");
  return f;
}

void WriteCameraYaml(const fs::path& path, const PinholeCamera& cam, bool rolling, double readout_s,
                     double inter_frame_delay_s) {
  std::ofstream f = OpenText(path);
  f << "# rsslam camera calibration\n"
    << "camera:\n"
    << "  model: pinhole\n"
    << "  width: " << cam.width << "\n"
    << "  height: " << cam.height << "\n"
    << "  intrinsics: [" << Num(cam.fx) << ", " << Num(cam.fy) << ", " << Num(cam.cx) << ", "
    << Num(cam.cy) << "]   # pixels; (0,0) is the centre of the first pixel\n"
    << "  distortion: []\n";
  if (rolling) {
    f << "rolling_shutter:\n"
      << "  readout_time_s: " << Num(readout_s) << "\n"
      << "  inter_frame_delay_s: " << Num(inter_frame_delay_s) << "\n"
      << "  row_order: top_to_bottom\n";
  }
  if (!f) throw InputError(path.string(), 0, "cannot write file");
}

void WriteTum(const fs::path& path, const Trajectory& poses, const std::string& what) {
  std::ofstream f = OpenText(path);
  f << "# " << what << "\n# timestamp tx ty tz qx qy qz qw (camera-to-world)\n";
  char buf[256];
  for (const StampedPose& p : poses) {
    const Vec3& t = p.T_w_c.translation();
    const Eigen::Quaterniond& q = p.T_w_c.so3().quaternion();
    std::snprintf(buf, sizeof(buf), "%.9f %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n", p.t, t.x(), t.y(),
                  t.z(), q.x(), q.y(), q.z(), q.w());
    f << buf;
  }
  if (!f) throw InputError(path.string(), 0, "cannot write file");
}

// A progress bar on a terminal, a plain line every 10% otherwise.
class Progress {
 public:
  Progress(int total, bool quiet) : total_(total), quiet_(quiet), tty_(isatty(2) != 0) {}
  void Update(int done) {
    if (quiet_) return;
    if (tty_) {
      const int width = 30, filled = done * width / total_;
      std::fprintf(stderr, "\rrendering [%s%s] %d/%d frames, %.1f frames/s",
                   std::string(filled, '#').c_str(), std::string(width - filled, '.').c_str(), done,
                   total_, done / std::max(1e-9, clock_.ElapsedSeconds()));
      if (done == total_) std::fputc('\n', stderr);
      std::fflush(stderr);
    } else if (done == total_ || done * 10 / total_ != (done - 1) * 10 / total_) {
      std::fprintf(stderr, "rendered %d/%d frames\n", done, total_);
    }
  }
  double seconds() const { return clock_.ElapsedSeconds(); }

 private:
  int total_;
  bool quiet_, tty_;
  Stopwatch clock_;
};

}  // namespace

namespace {

// The frame count from --frames / --duration (default 10 s; with a recorded trajectory, every
// frame its stretch holds, `available_s` seconds of motion).
int FrameCount(const SimulateArgs& a, double available_s) {
  if (a.frames != -1) {
    if (a.frames <= 0)
      BadOption("--frames: expected at least 1 frame, got " + std::to_string(a.frames));
    return a.frames;
  }
  if (a.duration_s != -1.0 && !(a.duration_s > 0.0 && a.duration_s <= 36000.0))
    BadOption("--duration: expected a time in (0, 36000] s, got " + Num(a.duration_s));
  if (a.duration_s < 0 && available_s > 0) {
    const int n = static_cast<int>(std::floor((available_s - a.readout_s) * a.fps + 1e-9)) + 1;
    if (n <= 0) BadOption("--trajectory: the recording is shorter than one frame");
    return n;
  }
  const double duration = a.duration_s > 0.0 ? a.duration_s : 10.0;
  const int frames = static_cast<int>(std::floor(duration * a.fps + 1e-9));
  if (frames <= 0) BadOption("--duration: " + Num(duration) + " s at --fps gives no frame");
  return frames;
}

PinholeCamera CameraOf(const SimulateArgs& a) {
  PinholeCamera cam;
  cam.width = a.width;
  cam.height = a.height;
  cam.fx = a.fx;
  cam.fy = a.fy > 0.0 ? a.fy : a.fx;
  cam.cx = std::isnan(a.cx) ? 0.5 * (a.width - 1) : a.cx;
  cam.cy = std::isnan(a.cy) ? 0.5 * (a.height - 1) : a.cy;
  if (const std::string p = cam.Problem(); !p.empty()) BadOption("camera: " + p);
  if (cam.width > 8192 || cam.height > 8192) BadOption("camera: image larger than 8192 px");
  return cam;
}

// Everything but the motion and the frame count, before touching the disk.
void CheckArgs(const SimulateArgs& a) {
  if (!(a.fps > 0.0 && a.fps <= 10000.0)) BadOption("--fps: expected a rate in (0, 10000] Hz");
  const double frame_interval = 1.0 / a.fps;
  if (!(a.readout_s >= 0.0))
    BadOption("--readout: expected a time >= 0 s, got " + Num(a.readout_s));
  if (a.readout_s > frame_interval * (1.0 + 1e-9))
    BadOption("--readout: " + Num(a.readout_s) + " s is longer than the frame interval " +
              Num(frame_interval) + " s (1 / --fps)");
  if (!(a.exposure_change >= 0.0 && a.exposure_change < 1.0))
    BadOption("--exposure-change: expected a relative gain amplitude in [0, 1)");
  if (a.out.empty()) BadOption("--out: expected an output folder");
  if (!(a.speed_scale > 0.0 && a.speed_scale <= 10.0))
    BadOption("--speed-scale: expected a factor in (0, 10], got " + Num(a.speed_scale));
  if (!(a.noise_sigma >= 0.0 && a.noise_sigma <= 100.0))
    BadOption("--noise: expected a sigma in [0, 100] grey levels, got " + Num(a.noise_sigma));
  if (a.supersample < 1 || a.supersample > 8)
    BadOption("--supersample: expected 1..8 samples per pixel side");
  if (!a.trajectory.empty() && a.speed_scale != 1.0)
    BadOption("--speed-scale does not go with --trajectory (the recording keeps its speed)");
  if (a.trajectory.empty() && (a.start_s >= 0 || !a.body_to_cam.empty()))
    BadOption("--start and --body-to-cam need --trajectory");
}

// --texture: natural (photos, procedural where none is installed), procedural, or image files
// for the walls.
void ChooseTextures(const SimulateArgs& a, sim::SceneOptions* so, nlohmann::json* j) {
  const bool natural = a.textures.empty() || (a.textures.size() == 1 && a.textures[0] == "natural");
  if (a.textures.size() == 1 && a.textures[0] == "procedural") {
    (*j)["textures"] = "procedural";
  } else if (natural) {
    so->photo_files = sim::NaturalPhotoFiles();
    if (so->photo_files.empty()) {
      if (!a.quiet) {
        std::fprintf(stderr,
                     "note: no natural textures in %s (Debian package python3-skimage); using "
                     "procedural textures\n",
                     sim::NaturalPhotoFolder().c_str());
      }
      (*j)["textures"] = "procedural";
    } else {
      so->textures = sim::TextureSource::kPhotos;
      (*j)["textures"] = "natural";
      (*j)["photos"] = so->photo_files;
    }
  } else {
    so->texture_files = a.textures;
    (*j)["textures"] = a.textures;
  }
}

nlohmann::json RateJson(const sim::RateStats& s) {
  return {{"mean", s.mean}, {"p95", s.p95}, {"max", s.max}};
}

struct Motion {
  sim::Scene scene;
  sim::ContinuousTrajectory traj;
  nlohmann::json json;
};

sim::RecordedMotion LoadRecorded(const SimulateArgs& a, double duration_s, Trajectory* samples) {
  const TrajectoryFormat fmt = a.trajectory_format == "auto"
                                   ? GuessTrajectoryFormat(a.trajectory)
                                   : ParseTrajectoryFormat(a.trajectory_format);
  const SE3 T_b_c = a.body_to_cam.empty() ? SE3() : ParseBodyToCamera(a.body_to_cam);
  if (!a.body_to_cam.empty() && fmt != TrajectoryFormat::kEuroc)
    BadOption("--body-to-cam: only an EuRoC ground truth is of the body");
  TrajectoryFile f = ReadTrajectoryFile(a.trajectory, fmt, "", T_b_c);
  if (!f.has_times) BadOption("--trajectory: expected a file with times (TUM or EuRoC csv)");
  *samples = std::move(f.poses);
  sim::RecordedMotionOptions o;
  o.start_s = a.start_s;
  o.duration_s = duration_s;
  return sim::RecordedMotion(*samples, o, a.trajectory);
}

// The twin of a recorded motion: the smoothed recording placed in a room built around it.
Motion RecordedTwin(const SimulateArgs& a, sim::SceneOptions so, int* frames) {
  Trajectory samples;
  // Without --frames / --duration: every frame of the rest of the recording.
  const bool whole = a.frames == -1 && a.duration_s == -1.0;
  *frames = FrameCount(a, whole ? LoadRecorded(a, -1.0, &samples).duration_s() : -1.0);
  const double interval = 1.0 / a.fps;
  auto curve = std::make_shared<sim::RecordedMotion>(
      LoadRecorded(a, std::max((*frames - 1) * interval + a.readout_s, interval), &samples));
  so.layout = sim::SceneLayout::kAroundPath;
  curve->PathBounds(&so.path_min_w, &so.path_max_w);
  Motion m{sim::Scene::Build(so), sim::ContinuousTrajectory::FromCurve(curve), {}};
  const sim::Similarity& S = curve->placement();
  const Eigen::Quaterniond& q = S.R.quaternion();
  const double t0 = curve->start_stamp_s(), t1 = t0 + curve->duration_s();
  const sim::RateStats raw = sim::RawAngularRate(samples, t0, t1, 0.0);
  const sim::RateStats raw30 = sim::RawAngularRate(samples, t0, t1, 30.0);
  const sim::RateStats smooth = sim::MeasureAngularRate(m.traj);
  m.json = {{"trajectory", a.trajectory},
            {"start_s", curve->start_offset_s()},
            {"start_stamp_s", t0},
            {"duration_s", curve->duration_s()},
            {"smoothing", "local linear fit per 1/30 s bin, cumulative cubic B-spline"},
            {"placement",
             {{"maps", "p_scene = scale * R * p_recording + t, R_scene_c = R * R_recording_c"},
              {"scale", S.scale},
              {"R_xyzw", {q.x(), q.y(), q.z(), q.w()}},
              {"t", {S.t.x(), S.t.y(), S.t.z()}}}},
            {"angular_rate_dps",
             {{"raw_samples", RateJson(raw)},
              {"raw_30hz", RateJson(raw30)},
              {"smoothed", RateJson(smooth)}}}};
  if (!a.body_to_cam.empty()) m.json["body_to_cam"] = a.body_to_cam;
  if (!a.quiet) {
    std::fprintf(stderr,
                 "recorded motion %s from %.2f s for %.2f s: angular rate mean / p95 / max "
                 "%.0f / %.0f / %.0f deg/s raw, %.0f / %.0f / %.0f at 30 Hz, %.0f / %.0f / %.0f "
                 "smoothed\n",
                 a.trajectory.c_str(), curve->start_offset_s(), curve->duration_s(), raw.mean,
                 raw.p95, raw.max, raw30.mean, raw30.p95, raw30.max, smooth.mean, smooth.p95,
                 smooth.max);
  }
  return m;
}

Motion PresetTwin(const SimulateArgs& a, sim::SceneOptions so, int* frames) {
  so.layout = ParseScene(a.scene);
  *frames = FrameCount(a, -1.0);
  sim::MotionOptions mo;
  mo.preset = ParsePreset(a.preset);
  mo.seed = a.seed;
  mo.speed_scale = a.speed_scale;
  // The motion covers the last frame's last row.
  const double interval = 1.0 / a.fps;
  mo.duration_s = std::max((*frames - 1) * interval + a.readout_s, interval);
  mo.Check();
  sim::Scene scene = sim::Scene::Build(so);
  sim::ContinuousTrajectory traj = sim::MakeTrajectory(mo, scene);
  return {std::move(scene), std::move(traj), {{"preset", a.preset}, {"scene", a.scene}}};
}

double PathLength(const Trajectory& poses) {
  double length = 0;
  for (size_t k = 1; k < poses.size(); ++k)
    length += (poses[k].T_w_c.translation() - poses[k - 1].T_w_c.translation()).norm();
  return length;
}

// Renders every frame pair into gs/ and rs/; returns the pose at each frame's first-row time.
Trajectory RenderFrames(const SimulateArgs& a, const Motion& m, const PinholeCamera& cam,
                        int frames, const fs::path& gs, const fs::path& rs, double* seconds) {
  sim::RenderOptions ro;
  ro.noise_sigma = a.noise_sigma;
  ro.noise_seed = a.seed;
  ro.supersample = a.supersample;
  ro.Check();
  const sim::Renderer renderer(m.scene, cam, ro);
  auto pose_at = [&m](double t) { return m.traj.T_w_c(t); };
  Trajectory frame_poses;
  Progress progress(frames, a.quiet);
  char name[32];
  for (int k = 0; k < frames; ++k) {
    const double t = k / a.fps;
    sim::FrameEffects fx;
    // A slow smooth exposure drift (auto-exposure), the same in both sequences.
    fx.gain = 1.0 + a.exposure_change * std::sin(6.283185307179586 * t / 7.0);
    fx.noise_key = static_cast<uint64_t>(k);
    const sim::RenderedFrame g = renderer.RenderGlobalShutter(m.traj.T_w_c(t), fx);
    const sim::RenderedFrame r = renderer.RenderRollingShutter(pose_at, t, a.readout_s, fx);
    std::snprintf(name, sizeof(name), "%06d.png", k);
    SaveImagePng8(g.image, (gs / "images" / name).string());
    SaveImagePng8(r.image, (rs / "images" / name).string());
    if (a.write_depth) {
      SaveImagePng16(g.depth, 5000.0, (gs / "depth" / name).string());
      SaveImagePng16(r.depth, 5000.0, (rs / "depth" / name).string());
    }
    frame_poses.push_back({t, m.traj.T_w_c(t)});
    progress.Update(k + 1);
  }
  *seconds = progress.seconds();
  return frame_poses;
}

void WriteDatasets(const SimulateArgs& a, const PinholeCamera& cam, const Motion& m,
                   const Trajectory& frame_poses, const fs::path& gs, const fs::path& rs) {
  const double frame_interval = 1.0 / a.fps;
  const Trajectory dense = m.traj.Sample(1000.0);
  for (const fs::path& d : {gs, rs}) {
    std::ofstream times = OpenText(d / "times.txt");
    char line[64];
    for (size_t k = 0; k < frame_poses.size(); ++k) {
      std::snprintf(line, sizeof(line), "%zu %.9f\n", k, frame_poses[k].t);
      times << line;
    }
    if (!times) throw InputError((d / "times.txt").string(), 0, "cannot write file");
    const bool rolling = d == rs;
    WriteCameraYaml(d / "camera.yaml", cam, rolling, a.readout_s, frame_interval - a.readout_s);
    WriteTum(d / "groundtruth.txt", frame_poses,
             "rsslam simulate: pose at each frame's first-row time");
    WriteTum(d / "groundtruth_dense.txt", dense, "rsslam simulate: pose every 1 ms");
  }
}

}  // namespace

int RunSimulate(const SimulateArgs& a) {
  // Validate everything before touching the disk (a recorded trajectory is read and checked).
  CheckArgs(a);
  if (a.trajectory.empty()) {
    ParsePreset(a.preset);
    ParseScene(a.scene);
  }
  const PinholeCamera cam = CameraOf(a);
  sim::SceneOptions so;
  so.seed = a.seed;
  nlohmann::json seq;
  ChooseTextures(a, &so, &seq);
  int frames = 0;
  const Motion m = a.trajectory.empty() ? PresetTwin(a, so, &frames) : RecordedTwin(a, so, &frames);
  if (frames > 1000000) BadOption("--frames: at most 1000000 frames");

  const fs::path out(a.out);
  const fs::path gs = out / "gs", rs = out / "rs";
  for (const fs::path& d : {gs / "images", rs / "images"}) CreateFolder(d);
  if (a.write_depth) {
    for (const fs::path& d : {gs / "depth", rs / "depth"}) CreateFolder(d);
  }
  double seconds = 0;
  const Trajectory frame_poses = RenderFrames(a, m, cam, frames, gs, rs, &seconds);
  WriteDatasets(a, cam, m, frame_poses, gs, rs);

  seq["motion"] = m.json;
  seq["frames"] = frames;
  seq["fps"] = a.fps;
  seq["readout_s"] = a.readout_s;
  seq["width"] = cam.width;
  seq["height"] = cam.height;
  seq["fx"] = cam.fx;
  seq["seed"] = a.seed;
  seq["path_length_m"] = PathLength(frame_poses);
  seq["angular_rate_dps"] = RateJson(sim::MeasureAngularRate(m.traj));  // what was rendered
  seq["render_frame_pairs_per_s"] = frames / std::max(1e-9, seconds);
  std::ofstream json = OpenText(out / "sequence.json");
  json << seq.dump(2) << "\n";
  if (!json) throw InputError((out / "sequence.json").string(), 0, "cannot write file");

  if (!a.quiet) {
    const sim::MotionStats ms = sim::MeasureMotion(m.traj);
    std::fprintf(stderr,
                 "wrote %d frames to %s and %s (%.1f frames/s incl. PNG writing); motion '%s': "
                 "linear mean %.2f max %.2f m/s, angular mean %.0f max %.0f deg/s\n",
                 frames, gs.string().c_str(), rs.string().c_str(), frames / seconds,
                 a.trajectory.empty() ? a.preset.c_str() : a.trajectory.c_str(), ms.mean_linear_mps,
                 ms.max_linear_mps, ms.mean_angular_dps, ms.max_angular_dps);
  }
  return 0;
}

void AddSimulateCommand(CLI::App& app, Action* action) {
  auto a = std::make_shared<SimulateArgs>();
  CLI::App* sub = app.add_subcommand(
      "simulate", "Render synthetic global- and rolling-shutter sequences of one motion");
  sub->add_option("--out", a->out, "Output folder (gets gs/ and rs/)")->required();
  auto* trajectory = sub->add_option(
      "--trajectory", a->trajectory,
      "Render along this recorded camera trajectory (TUM, or EuRoC csv) instead of a preset, in "
      "a room built around it");
  sub->add_option("--preset", a->preset, "Motion: slow, medium, fast, shake, loop or handheld")
      ->capture_default_str()
      ->excludes(trajectory);
  sub->add_option("--scene", a->scene, "Scene layout: room or boxes")
      ->capture_default_str()
      ->excludes(trajectory);
  sub->add_option("--trajectory-format", a->trajectory_format,
                  "Format of --trajectory: auto (.csv is EuRoC), tum or euroc")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "tum", "euroc"}));
  sub->add_option("--start", a->start_s,
                  "Start of the stretch of --trajectory, seconds after its first sample "
                  "(default: as early as the smoothing allows)");
  sub->add_option("--body-to-cam", a->body_to_cam,
                  "EuRoC --trajectory: T_b_c as 'tx ty tz qx qy qz qw', a row-major 4x4 or a "
                  "calibration file with one (sensor.yaml); camera = T_w_b * T_b_c");
  auto* frames = sub->add_option("--frames", a->frames, "Number of frames");
  sub->add_option("--duration", a->duration_s,
                  "Length in seconds (default 10; with --trajectory the rest of the recording)")
      ->excludes(frames);
  sub->add_option("--fps", a->fps, "Frame rate (Hz)")->capture_default_str();
  sub->add_option("--readout", a->readout_s, "Rolling-shutter readout time of a whole frame (s)")
      ->capture_default_str();
  sub->add_option("--width", a->width, "Image width (px)")->capture_default_str();
  sub->add_option("--height", a->height, "Image height (px)")->capture_default_str();
  sub->add_option("--fx", a->fx, "Focal length (px)")->capture_default_str();
  sub->add_option("--fy", a->fy, "Vertical focal length (px; default = fx)");
  sub->add_option("--cx", a->cx, "Principal point x (px; default image centre)");
  sub->add_option("--cy", a->cy, "Principal point y (px; default image centre)");
  sub->add_option("--seed", a->seed, "Seed of the scene, motion and noise")->capture_default_str();
  sub->add_option("--speed-scale", a->speed_scale, "Multiplies all speeds")->capture_default_str();
  sub->add_option("--noise", a->noise_sigma, "Gaussian sensor noise sigma (grey levels)")
      ->capture_default_str();
  sub->add_option("--exposure-change", a->exposure_change,
                  "Amplitude of a slow relative gain drift (0 = constant exposure)")
      ->capture_default_str();
  sub->add_option("--supersample", a->supersample,
                  "Samples per pixel side at geometry edges (anti-aliasing)")
      ->capture_default_str();
  sub->add_option("--texture", a->textures,
                  "natural (photographs; procedural where none is installed), procedural, or "
                  "image files to put on the walls (cycled)")
      ->default_str("natural");
  sub->add_flag("--write-depth", a->write_depth,
                "Also write depth/ (16-bit PNG, 5000 = 1 m, 0 = no depth)");
  sub->add_flag("--quiet", a->quiet, "No progress output");
  sub->callback([a, action] { *action = [a] { return RunSimulate(*a); }; });
}

}  // namespace rsslam::app

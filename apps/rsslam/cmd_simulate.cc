// rsslam simulate: renders one smooth hand-held motion through a synthetic room twice, with a
// global shutter (DIR/gs) and a rolling shutter (DIR/rs), each a dataset `rsslam run --dataset`
// reads with no other flag:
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
#include <sstream>

#include "commands.h"
#include "rsslam/image/image_io.h"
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
  BadOption("--preset: expected slow, medium, fast, shake or loop, got '" + s + "'");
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

int RunSimulate(const SimulateArgs& a) {
  // Validate everything before touching the disk.
  const sim::MotionPreset preset = ParsePreset(a.preset);
  const sim::SceneLayout layout = ParseScene(a.scene);
  if (!(a.fps > 0.0 && a.fps <= 10000.0)) BadOption("--fps: expected a rate in (0, 10000] Hz");
  const double frame_interval = 1.0 / a.fps;
  if (!(a.readout_s >= 0.0))
    BadOption("--readout: expected a time >= 0 s, got " + Num(a.readout_s));
  if (a.readout_s > frame_interval * (1.0 + 1e-9))
    BadOption("--readout: " + Num(a.readout_s) + " s is longer than the frame interval " +
              Num(frame_interval) + " s (1 / --fps)");
  int frames = a.frames;
  if (a.frames == -1) {
    if (a.duration_s != -1.0 && !(a.duration_s > 0.0 && a.duration_s <= 36000.0))
      BadOption("--duration: expected a time in (0, 36000] s, got " + Num(a.duration_s));
    const double duration = a.duration_s > 0.0 ? a.duration_s : 10.0;
    frames = static_cast<int>(std::floor(duration * a.fps + 1e-9));
    if (frames <= 0) BadOption("--duration: " + Num(duration) + " s at --fps gives no frame");
  } else if (a.frames <= 0) {
    BadOption("--frames: expected at least 1 frame, got " + std::to_string(a.frames));
  }
  if (frames > 1000000) BadOption("--frames: at most 1000000 frames");
  PinholeCamera cam;
  cam.width = a.width;
  cam.height = a.height;
  cam.fx = a.fx;
  cam.fy = a.fy > 0.0 ? a.fy : a.fx;
  cam.cx = std::isnan(a.cx) ? 0.5 * (a.width - 1) : a.cx;
  cam.cy = std::isnan(a.cy) ? 0.5 * (a.height - 1) : a.cy;
  if (const std::string p = cam.Problem(); !p.empty()) BadOption("camera: " + p);
  if (cam.width > 8192 || cam.height > 8192) BadOption("camera: image larger than 8192 px");
  if (!(a.exposure_change >= 0.0 && a.exposure_change < 1.0))
    BadOption("--exposure-change: expected a relative gain amplitude in [0, 1)");
  if (a.out.empty()) BadOption("--out: expected an output folder");
  if (!(a.speed_scale > 0.0 && a.speed_scale <= 10.0))
    BadOption("--speed-scale: expected a factor in (0, 10], got " + Num(a.speed_scale));
  if (!(a.noise_sigma >= 0.0 && a.noise_sigma <= 100.0))
    BadOption("--noise: expected a sigma in [0, 100] grey levels, got " + Num(a.noise_sigma));
  if (a.supersample < 1 || a.supersample > 8)
    BadOption("--supersample: expected 1..8 samples per pixel side");

  sim::SceneOptions so;
  so.layout = layout;
  so.seed = a.seed;
  so.texture_files = a.textures;
  sim::MotionOptions mo;
  mo.preset = preset;
  mo.seed = a.seed;
  mo.speed_scale = a.speed_scale;
  // The motion covers the last frame's last row.
  mo.duration_s = std::max((frames - 1) * frame_interval + a.readout_s, frame_interval);
  mo.Check();
  sim::RenderOptions ro;
  ro.noise_sigma = a.noise_sigma;
  ro.noise_seed = a.seed;
  ro.supersample = a.supersample;
  ro.Check();

  const fs::path out(a.out);
  const fs::path gs = out / "gs", rs = out / "rs";
  for (const fs::path& d : {gs / "images", rs / "images"}) CreateFolder(d);
  if (a.write_depth) {
    for (const fs::path& d : {gs / "depth", rs / "depth"}) CreateFolder(d);
  }

  const sim::Scene scene = sim::Scene::Build(so);
  const sim::ContinuousTrajectory traj = sim::MakeTrajectory(mo, scene);
  const sim::Renderer renderer(scene, cam, ro);
  auto pose_at = [&traj](double t) { return traj.T_w_c(t); };

  Trajectory frame_poses;
  Progress progress(frames, a.quiet);
  char name[32];
  for (int k = 0; k < frames; ++k) {
    const double t = k * frame_interval;
    sim::FrameEffects fx;
    // A slow smooth exposure drift (auto-exposure), the same in both sequences.
    fx.gain = 1.0 + a.exposure_change * std::sin(6.283185307179586 * t / 7.0);
    fx.noise_key = static_cast<uint64_t>(k);
    const sim::RenderedFrame g = renderer.RenderGlobalShutter(traj.T_w_c(t), fx);
    const sim::RenderedFrame r = renderer.RenderRollingShutter(pose_at, t, a.readout_s, fx);
    std::snprintf(name, sizeof(name), "%06d.png", k);
    SaveImagePng8(g.image, (gs / "images" / name).string());
    SaveImagePng8(r.image, (rs / "images" / name).string());
    if (a.write_depth) {
      SaveImagePng16(g.depth, 5000.0, (gs / "depth" / name).string());
      SaveImagePng16(r.depth, 5000.0, (rs / "depth" / name).string());
    }
    frame_poses.push_back({t, traj.T_w_c(t)});
    progress.Update(k + 1);
  }

  const Trajectory dense = traj.Sample(1000.0);
  for (const fs::path& d : {gs, rs}) {
    std::ofstream times = OpenText(d / "times.txt");
    char line[64];
    for (int k = 0; k < frames; ++k) {
      std::snprintf(line, sizeof(line), "%d %.9f\n", k, frame_poses[k].t);
      times << line;
    }
    if (!times) throw InputError((d / "times.txt").string(), 0, "cannot write file");
    const bool rolling = d == rs;
    WriteCameraYaml(d / "camera.yaml", cam, rolling, a.readout_s, frame_interval - a.readout_s);
    WriteTum(d / "groundtruth.txt", frame_poses,
             "rsslam simulate: pose at each frame's first-row time");
    WriteTum(d / "groundtruth_dense.txt", dense, "rsslam simulate: pose every 1 ms");
  }

  if (!a.quiet) {
    const sim::MotionStats m = sim::MeasureMotion(traj);
    std::fprintf(stderr,
                 "wrote %d frames to %s and %s (%.1f frames/s incl. PNG writing); motion '%s': "
                 "linear mean %.2f max %.2f m/s, angular mean %.0f max %.0f deg/s\n",
                 frames, gs.string().c_str(), rs.string().c_str(), frames / progress.seconds(),
                 a.preset.c_str(), m.mean_linear_mps, m.max_linear_mps, m.mean_angular_dps,
                 m.max_angular_dps);
  }
  return 0;
}

void AddSimulateCommand(CLI::App& app, Action* action) {
  auto a = std::make_shared<SimulateArgs>();
  CLI::App* sub = app.add_subcommand(
      "simulate", "Render synthetic global- and rolling-shutter sequences of one motion");
  sub->add_option("--out", a->out, "Output folder (gets gs/ and rs/)")->required();
  sub->add_option("--preset", a->preset, "Motion: slow, medium, fast, shake or loop")
      ->capture_default_str();
  sub->add_option("--scene", a->scene, "Scene layout: room or boxes")->capture_default_str();
  auto* frames = sub->add_option("--frames", a->frames, "Number of frames");
  sub->add_option("--duration", a->duration_s, "Length in seconds (default 10)")->excludes(frames);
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
  sub->add_option("--texture", a->textures, "Image files to put on the walls (cycled)");
  sub->add_flag("--write-depth", a->write_depth,
                "Also write depth/ (16-bit PNG, 5000 = 1 m, 0 = no depth)");
  sub->add_flag("--quiet", a->quiet, "No progress output");
  sub->callback([a, action] { *action = [a] { return RunSimulate(*a); }; });
}

}  // namespace rsslam::app

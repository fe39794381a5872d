// sim/: synthetic textured scenes, continuous hand-held trajectories, global- and rolling-shutter
// rendering with exact ground truth (issue "rsslam simulate"). This header is the contract other
// modules' tests rely on; the implementation may add to it but not change these signatures.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "rsslam/camera/pinhole.h"
#include "rsslam/geometry/se3.h"
#include "rsslam/geometry/trajectory.h"
#include "rsslam/image/image.h"

namespace rsslam::sim {

enum class SceneLayout { kRoom, kBoxes };

struct SceneOptions {
  SceneLayout layout = SceneLayout::kRoom;
  uint64_t seed = 0;                       // textures are generated from it
  std::vector<std::string> texture_files;  // optional user photos for the walls
  void Check() const;                      // throws InputError
};

class Scene {
 public:
  static Scene Build(const SceneOptions& options);
  // Casts a world ray; returns false on a miss. `footprint_m` is the ray's pixel footprint at
  // distance 1 (for mip-mapped anti-aliasing). Outputs distance along the unit ray and intensity.
  bool Cast(const Vec3& origin_w, const Vec3& dir_w_unit, double footprint_m, double* distance,
            float* intensity) const;
  struct Impl;
  std::shared_ptr<const Impl> impl;
};

enum class MotionPreset { kSlow, kMedium, kFast, kShake, kLoop };

struct MotionOptions {
  MotionPreset preset = MotionPreset::kSlow;
  double speed_scale = 1.0;
  uint64_t seed = 0;
  double duration_s = 10.0;
  void Check() const;
};

// Smooth (C² or better) camera-to-world trajectory, queryable at any time in [0, duration].
class ContinuousTrajectory {
 public:
  SE3 T_w_c(double t_s) const;
  double duration_s() const;
  struct Impl;
  std::shared_ptr<const Impl> impl;
};

ContinuousTrajectory MakeTrajectory(const MotionOptions& options, const Scene& scene);

struct RenderOptions {
  int supersample = 2;              // samples per pixel side (anti-aliasing)
  double noise_sigma = 0.0;         // additive Gaussian sensor noise, grey levels
  uint64_t noise_seed = 0;
  void Check() const;
};

struct RenderedFrame {
  ImageF image;  // grey, [0, 255]
  ImageF depth;  // z-depth in metres of every pixel (global shutter only; 0 on a miss)
};

class Renderer {
 public:
  Renderer(Scene scene, const PinholeCamera& camera, const RenderOptions& options);
  // Every row at T_w_c.
  RenderedFrame RenderGlobalShutter(const SE3& T_w_c) const;
  // Row r exposed at timing.RowTime(t_first_row_s, r, H): pose T_w_c_at(that time).
  ImageF RenderRollingShutter(const std::function<SE3(double)>& T_w_c_at, double t_first_row_s,
                              double readout_s) const;

 private:
  Scene scene_;
  PinholeCamera camera_;
  RenderOptions options_;
};

}  // namespace rsslam::sim

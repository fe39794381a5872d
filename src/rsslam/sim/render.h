// Global- and rolling-shutter rendering of a Scene by per-pixel ray casting.
//
// Anti-aliasing: every pixel's centre ray samples the surface's texture through its mip chain
// with the pixel's footprint (trilinear), which removes texture aliasing; pixels where the centre
// rays of neighbouring pixels hit different surfaces (geometry edges, occlusion boundaries) are
// additionally supersampled supersample × supersample. Depth is the exact z-depth of the pixel
// centre's ray. Rows are rendered in parallel; the result does not depend on the thread count.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "rsslam/camera/pinhole.h"
#include "rsslam/geometry/se3.h"
#include "rsslam/image/image.h"
#include "rsslam/sim/scene.h"

namespace rsslam::sim {

struct RenderOptions {
  int supersample = 2;              // samples per pixel side (anti-aliasing)
  bool supersample_all = false;     // supersample every pixel, not only geometry edges (slow)
  double noise_sigma = 0.0;         // additive Gaussian sensor noise, grey levels
  uint64_t noise_seed = 0;
  int num_threads = 0;              // rendering threads; 0 = all cores
  void Check() const;
};

struct RenderedFrame {
  ImageF image;  // grey, [0, 255]
  ImageF depth;  // z-depth in metres of every pixel (0 on a miss); rolling shutter: each row in
                 // the camera of that row's pose
};

// Per-frame photometric effects: exposure gain/offset (I' = gain · I + offset) and which noise
// pattern this frame gets (the noise of a pixel is a hash of noise_seed, noise_key and the pixel,
// so a frame re-rendered with the same key is bit-identical).
struct FrameEffects {
  double gain = 1.0;
  double offset = 0.0;
  uint64_t noise_key = 0;
};

class Renderer {
 public:
  Renderer(Scene scene, const PinholeCamera& camera, const RenderOptions& options);
  // Every row at T_w_c.
  RenderedFrame RenderGlobalShutter(const SE3& T_w_c) const;
  RenderedFrame RenderGlobalShutter(const SE3& T_w_c, const FrameEffects& effects) const;
  // Row r exposed at timing.RowTime(t_first_row_s, r, H): pose T_w_c_at(that time).
  ImageF RenderRollingShutter(const std::function<SE3(double)>& T_w_c_at, double t_first_row_s,
                              double readout_s) const;
  RenderedFrame RenderRollingShutter(const std::function<SE3(double)>& T_w_c_at,
                                     double t_first_row_s, double readout_s,
                                     const FrameEffects& effects) const;
  // The general form: row r seen from T_w_c_rows[r] (size = image height).
  RenderedFrame RenderRows(const std::vector<SE3>& T_w_c_rows, const FrameEffects& effects) const;

  const PinholeCamera& camera() const { return camera_; }
  const Scene& scene() const { return scene_; }

 private:
  Scene scene_;
  PinholeCamera camera_;
  RenderOptions options_;
};

}  // namespace rsslam::sim

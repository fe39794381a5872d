// Helpers shared by the depth tests and benchmark: a sequence of the simulator's `slow` preset
// (sim/: a textured room, a hand-held path, exact z-depth) in normalised units (mean
// ground-truth inverse depth of the first frame = 1), and accuracy statistics.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "rsslam/depth/depth_update.h"
#include "rsslam/image/gradient.h"
#include "rsslam/map/keyframe.h"
#include "rsslam/sim/sim.h"

namespace rsslam::depth::testing {

struct RenderedView {
  Frame frame;
  ImageF z_depth;  // metres
};

// A pinhole camera of about the simulator's 640 × 480 field of view (f = 0.78 · width).
inline PinholeCamera TestCamera(int width, int height) {
  return PinholeCamera::Centred(width, height, 0.78 * width);
}

class TestSequence {
 public:
  static constexpr double kFrameRateHz = 30.0;  // as `rsslam simulate`

  // Global-shutter, noise-free views of the `slow` preset (what `rsslam simulate --preset slow`
  // renders before its sensor noise). `texels_per_m` below the simulator's 200 keeps scene
  // building cheap for small images.
  TestSequence(int width, int height, double texels_per_m = 120.0, uint64_t seed = 3)
      : camera_(TestCamera(width, height)) {
    sim::SceneOptions so;
    so.seed = seed;
    so.texels_per_m = texels_per_m;
    so.num_threads = 1;
    scene_ = sim::Scene::Build(so);
    sim::MotionOptions mo;
    mo.preset = sim::MotionPreset::kSlow;
    mo.seed = seed;
    mo.duration_s = 4.0;
    trajectory_ = sim::MakeTrajectory(mo, scene_);
    const RenderedView v0 = View(0);
    double sum = 0;
    int n = 0;
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x)
        if (v0.z_depth(x, y) > 0) {
          sum += 1.0 / v0.z_depth(x, y);
          ++n;
        }
    unit_m_ = n / sum;
  }

  const PinholeCamera& camera() const { return camera_; }
  double unit_m() const { return unit_m_; }  // metres per normalised unit

  SE3 T_w_c(int k) const { return trajectory_.T_w_c(k / kFrameRateHz); }

  RenderedView View(int k) const {
    sim::RenderOptions ro;
    ro.num_threads = 1;
    const sim::Renderer renderer(scene_, camera_, ro);
    sim::RenderedFrame f = renderer.RenderGlobalShutter(T_w_c(k));
    RenderedView v;
    v.z_depth = std::move(f.depth);
    v.frame = Frame::Build(k, k / kFrameRateHz, f.image, camera_, 3);
    v.frame.T_w_c = T_w_c(k);
    return v;
  }

  // A noise-free frame whose row r is seen from T_w_c_rows[r] (size: the image height), e.g. a
  // rolling-shutter frame of any intra-frame motion.
  ImageF RenderRows(const std::vector<SE3>& T_w_c_rows) const {
    sim::RenderOptions ro;
    ro.num_threads = 1;
    const sim::Renderer renderer(scene_, camera_, ro);
    return renderer.RenderRows(T_w_c_rows, sim::FrameEffects()).image;
  }
  // The same with its depth (each row's z-depth in that row's camera) as view k's frame.
  RenderedView ViewRows(int k, const std::vector<SE3>& T_w_c_rows) const {
    sim::RenderOptions ro;
    ro.num_threads = 1;
    const sim::Renderer renderer(scene_, camera_, ro);
    sim::RenderedFrame f = renderer.RenderRows(T_w_c_rows, sim::FrameEffects());
    RenderedView v;
    v.z_depth = std::move(f.depth);
    v.frame = Frame::Build(k, k / kFrameRateHz, f.image, camera_, 3);
    v.frame.T_w_c = T_w_c_rows.front();
    return v;
  }

  // Pose of view b relative to view a (a → b), translation in normalised units.
  SE3 T_b_a(int b, int a) const {
    SE3 T = T_w_c(b).Inverse() * T_w_c(a);
    T.translation() /= unit_m_;
    return T;
  }

 private:
  PinholeCamera camera_;
  sim::Scene scene_;
  sim::ContinuousTrajectory trajectory_;
  double unit_m_ = 1.0;
};

struct Accuracy {
  int candidates = 0;                  // pixels with |∇I| ≥ min_gradient and known depth
  int estimated = 0;                   // ... of which carry an estimate
  double coverage = 0;                 // estimated / candidates
  int valid = 0;                       // all valid pixels with known depth
  double median_rel = 0, p95_rel = 0;  // relative inverse-depth error over valid pixels
  double std_normalised = 0;           // std of (error / predicted σ)
  double robust_std_normalised = 0;    // 1.4826 × median absolute deviation of the same
  double frac_beyond_5_sigma = 0;      // fraction of valid pixels with |error| > 5 σ
  int bad = 0;                         // valid pixels with relative error > bad_rel
  int bad_edge = 0;                    // ... of which within 2 px of a depth discontinuity
  int bad_gross = 0;                   // ... of which with relative error > 50 %
};

inline double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * v.size()));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

inline Accuracy Evaluate(const Keyframe& kf, const ImageF& z_depth, double unit_m,
                         float min_gradient, double bad_rel = 0.15, bool smoothed = false) {
  Accuracy a;
  const DepthMap& dm = kf.depth;
  std::vector<double> rel, norm;
  for (int y = 0; y < dm.height; ++y) {
    for (int x = 0; x < dm.width; ++x) {
      const float z = z_depth(x, y);
      if (!(z > 0)) continue;
      const int i = dm.index(x, y);
      const bool candidate =
          GradientNorm2At(kf.frame.image(0), x, y) >= min_gradient * min_gradient;
      if (candidate) {
        ++a.candidates;
        if (dm.valid[i]) ++a.estimated;
      }
      if (!dm.valid[i]) continue;
      const double gt = unit_m / z;
      const double est = smoothed ? dm.idepth_smoothed[i] : dm.idepth[i];
      rel.push_back(std::abs(est - gt) / gt);
      norm.push_back((est - gt) / std::sqrt(dm.idepth_var[i]));
      if (rel.back() > bad_rel) {
        ++a.bad;
        // Where the bad estimates are: next to a depth discontinuity (within 2 px), and gross.
        bool edge = false;
        for (int dy = -2; dy <= 2; ++dy)
          for (int dx = -2; dx <= 2; ++dx) {
            const int xx = std::clamp(x + dx, 0, dm.width - 1);
            const int yy = std::clamp(y + dy, 0, dm.height - 1);
            const float zn = z_depth(xx, yy);
            if (!(zn > 0) || std::abs(zn - z) > 0.05f * z) edge = true;
          }
        if (edge) ++a.bad_edge;
        if (std::abs(est - gt) / gt > 0.5) ++a.bad_gross;
      }
    }
  }
  a.valid = static_cast<int>(rel.size());
  a.coverage = a.candidates > 0 ? static_cast<double>(a.estimated) / a.candidates : 0;
  a.median_rel = Percentile(rel, 0.5);
  a.p95_rel = Percentile(rel, 0.95);
  double m = 0, s = 0;
  for (double v : norm) m += v;
  m /= std::max<size_t>(1, norm.size());
  for (double v : norm) s += (v - m) * (v - m);
  a.std_normalised = std::sqrt(s / std::max<size_t>(1, norm.size()));
  {
    const double med = Percentile(norm, 0.5);
    std::vector<double> dev;
    int beyond = 0;
    for (double v : norm) {
      dev.push_back(std::abs(v - med));
      if (std::abs(v) > 5) ++beyond;
    }
    a.robust_std_normalised = 1.4826 * Percentile(dev, 0.5);
    a.frac_beyond_5_sigma = static_cast<double>(beyond) / std::max<size_t>(1, norm.size());
  }
  return a;
}

}  // namespace rsslam::depth::testing

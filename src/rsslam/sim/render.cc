#include "rsslam/sim/render.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>

#include "rsslam/camera/rolling_shutter.h"
#include "rsslam/sim/random.h"
#include "rsslam/sim/scene_impl.h"
#include "rsslam/util/error.h"

namespace rsslam::sim {

void RenderOptions::Check() const {
  if (supersample < 1 || supersample > 8)
    throw InputError("", 0, "supersampling must be 1..8 samples per pixel side");
  if (!(noise_sigma >= 0.0 && noise_sigma <= 100.0))
    throw InputError("", 0, "noise sigma must be in [0, 100] grey levels");
  if (num_threads < 0) throw InputError("", 0, "render threads must be >= 0");
}

namespace {

// Runs fn(y, worker) for every row y in [0, rows) on `threads` workers (chunks of rows taken in
// turn; each row is written by exactly one worker, so results do not depend on the scheduling).
// `worker` in [0, threads) indexes per-worker scratch.
template <typename Fn>
void ParallelRows(int rows, int threads, const Fn& fn) {
  constexpr int kChunk = 8;
  std::atomic<int> next{0};
  auto work = [&](int worker) {
    for (int y0 = next.fetch_add(kChunk); y0 < rows; y0 = next.fetch_add(kChunk)) {
      const int y1 = std::min(rows, y0 + kChunk);
      for (int y = y0; y < y1; ++y) fn(y, worker);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work, t);
  work(0);
  for (std::thread& t : pool) t.join();
}

// Standard normal from a 64-bit hash (Box–Muller on its two halves).
float GaussianFromBits(uint64_t bits) {
  const double u1 = (static_cast<double>(bits >> 32) + 1.0) * 0x1.0p-32;  // (0, 1]
  const double u2 = static_cast<double>(bits & 0xffffffffull) * 0x1.0p-32;
  return static_cast<float>(std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2));
}

// The rays of image row y' (fractional for sub-samples) seen from row y's pose:
// D(x) = D0 + x · Dx.
class RowAimer {
 public:
  RowAimer(const Scene::Impl& scene, const PinholeCamera& camera,
           const std::vector<SE3>& T_w_c_rows)
      : scene_(scene),
        camera_(camera),
        T_w_c_rows_(T_w_c_rows),
        R_(T_w_c_rows.size()),
        inv_fx_(1.0 / camera.fx),
        inv_fy_(1.0 / camera.fy) {
    for (size_t y = 0; y < R_.size(); ++y) R_[y] = T_w_c_rows[y].rotationMatrix();
  }

  void Aim(int y, double y_sub, RowCaster* caster) const {
    const double b = (y_sub - camera_.cy) * inv_fy_;
    const Vec3 d0 = R_[y].col(0) * (-camera_.cx * inv_fx_) + R_[y].col(1) * b + R_[y].col(2);
    caster->Reset(scene_, T_w_c_rows_[y].translation(), d0, R_[y].col(0) * inv_fx_);
  }

 private:
  const Scene::Impl& scene_;
  const PinholeCamera& camera_;
  const std::vector<SE3>& T_w_c_rows_;
  std::vector<Mat3> R_;
  const double inv_fx_, inv_fy_;
};

// Pass 1 for row y: the centre ray of every pixel (intensity, z-depth, surface id or -1).
void CastCentreRow(const RowAimer& aimer, int y, double pixel_angle, RowCaster* caster,
                   RenderedFrame* out, int* ids) {
  aimer.Aim(y, y, caster);
  float* img = out->image.row(y);
  float* dep = out->depth.row(y);
  SceneHit hit;
  for (int x = 0; x < out->image.width(); ++x) {
    if (caster->Cast(x, pixel_angle, &hit)) {
      img[x] = hit.intensity;
      dep[x] = static_cast<float>(hit.distance);
      ids[x] = hit.surface;
    } else {
      img[x] = 0.0f;
      dep[x] = 0.0f;
      ids[x] = -1;
    }
  }
}

// Pass 2 for row y: pixels on geometry edges (a neighbour sees another surface), or all with
// supersample_all, become the mean of ss × ss sub-samples.
void SupersampleEdgeRow(const RowAimer& aimer, int y, int H, const std::vector<int>& surface,
                        int ss, bool all, double pixel_angle, RowCaster* sub_rows, ImageF* image) {
  const int W = image->width();
  const int* ids = surface.data() + static_cast<size_t>(y) * W;
  const int* up = y > 0 ? ids - W : ids;
  const int* down = y < H - 1 ? ids + W : ids;
  float* img = image->row(y);
  bool aimed = false;  // sub-sample rows are aimed on the row's first edge pixel
  SceneHit hit;
  for (int x = 0; x < W; ++x) {
    const int id = ids[x];
    const bool edge = all || up[x] != id || down[x] != id || (x > 0 && ids[x - 1] != id) ||
                      (x < W - 1 && ids[x + 1] != id);
    if (!edge) continue;
    if (!aimed) {
      for (int j = 0; j < ss; ++j) aimer.Aim(y, y + (j + 0.5) / ss - 0.5, &sub_rows[j]);
      aimed = true;
    }
    float sum = 0.0f;
    for (int j = 0; j < ss; ++j) {
      for (int i = 0; i < ss; ++i) {
        if (sub_rows[j].Cast(x + (i + 0.5) / ss - 0.5, pixel_angle / ss, &hit))
          sum += hit.intensity;
      }
    }
    img[x] = sum / static_cast<float>(ss * ss);
  }
}

// Pass 2, then for row y: exposure (gain, offset) and the pixel's hashed sensor noise, clamped
// to grey levels.
void ExposeRow(int y, const RenderOptions& options, const FrameEffects& effects, ImageF* image) {
  const int W = image->width();
  const float gain = static_cast<float>(effects.gain);
  const float offset = static_cast<float>(effects.offset);
  const float sigma = static_cast<float>(options.noise_sigma);
  float* img = image->row(y);
  for (int x = 0; x < W; ++x) {
    float v = gain * img[x] + offset;
    if (sigma > 0.0f) {
      const uint64_t key = static_cast<uint64_t>(y) * static_cast<uint64_t>(W) + x;
      v += sigma * GaussianFromBits(HashWords(options.noise_seed, effects.noise_key, key));
    }
    img[x] = std::clamp(v, 0.0f, 255.0f);
  }
}

}  // namespace

Renderer::Renderer(Scene scene, const PinholeCamera& camera, const RenderOptions& options)
    : scene_(std::move(scene)), camera_(camera), options_(options) {
  RSSLAM_CHECK(scene_.impl != nullptr);
  const std::string problem = camera_.Problem();
  if (!problem.empty()) throw InputError("", 0, "simulated camera: " + problem);
  options_.Check();
}

RenderedFrame Renderer::RenderGlobalShutter(const SE3& T_w_c) const {
  return RenderGlobalShutter(T_w_c, FrameEffects{});
}

RenderedFrame Renderer::RenderGlobalShutter(const SE3& T_w_c, const FrameEffects& effects) const {
  return RenderRows(std::vector<SE3>(camera_.height, T_w_c), effects);
}

ImageF Renderer::RenderRollingShutter(const std::function<SE3(double)>& T_w_c_at,
                                      double t_first_row_s, double readout_s) const {
  return RenderRollingShutter(T_w_c_at, t_first_row_s, readout_s, FrameEffects{}).image;
}

RenderedFrame Renderer::RenderRollingShutter(const std::function<SE3(double)>& T_w_c_at,
                                             double t_first_row_s, double readout_s,
                                             const FrameEffects& effects) const {
  RollingShutterTiming timing;
  timing.readout_s = readout_s;
  const std::string problem = timing.Problem();
  if (!problem.empty()) throw InputError("", 0, problem);
  std::vector<SE3> rows(camera_.height);
  for (int r = 0; r < camera_.height; ++r) {
    rows[r] = T_w_c_at(timing.RowTime(t_first_row_s, r, camera_.height));
  }
  return RenderRows(rows, effects);
}

RenderedFrame Renderer::RenderRows(const std::vector<SE3>& T_w_c_rows,
                                   const FrameEffects& effects) const {
  const int W = camera_.width, H = camera_.height;
  RSSLAM_CHECK(static_cast<int>(T_w_c_rows.size()) == H);
  const int threads = options_.num_threads > 0
                          ? options_.num_threads
                          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));

  RenderedFrame out;
  out.image.Reset(W, H);
  out.depth.Reset(W, H);
  std::vector<int> surface(static_cast<size_t>(W) * H);
  const RowAimer aimer(*scene_.impl, camera_, T_w_c_rows);
  // Angular size of a pixel at the optical axis. With rays D = R (a, b, 1) the ray parameter t is
  // the z-depth and the footprint perpendicular to the ray is pixel_angle · t at any pixel (the
  // pixel's angular size cos α / f times the distance t / cos α).
  const double pixel_angle = 2.0 / (camera_.fx + camera_.fy);
  // Per-worker casters: the centre row and the sub-sample rows.
  const int ss = options_.supersample;
  std::vector<std::vector<RowCaster>> casters(threads, std::vector<RowCaster>(1 + ss));

  ParallelRows(H, threads, [&](int y, int worker) {
    CastCentreRow(aimer, y, pixel_angle, &casters[worker][0], &out,
                  surface.data() + static_cast<size_t>(y) * W);
  });
  ParallelRows(H, threads, [&](int y, int worker) {
    if (ss > 1) {
      SupersampleEdgeRow(aimer, y, H, surface, ss, options_.supersample_all, pixel_angle,
                         casters[worker].data() + 1, &out.image);
    }
    ExposeRow(y, options_, effects, &out.image);
  });
  return out;
}

}  // namespace rsslam::sim

#include "rsslam/sim/texture.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "rsslam/sim/random.h"

namespace rsslam::sim {

MipTexture::MipTexture(ImageF level0) {
  RSSLAM_CHECK(level0.width() >= 2 && level0.height() >= 2);
  levels_.push_back(std::move(level0));
  while (levels_.back().width() >= 4 && levels_.back().height() >= 4) {
    levels_.push_back(Downsample2x2(levels_.back()));
  }
}

float MipTexture::SampleLevel(int l, float u, float v) const {
  const ImageF& img = levels_[l];
  // Level-l coordinate of a level-0 coordinate: x_l = (x_0 + 0.5) / 2^l − 0.5.
  const float scale = 1.0f / static_cast<float>(1 << l);
  float x = (u + 0.5f) * scale - 0.5f;
  float y = (v + 0.5f) * scale - 0.5f;
  const float xmax = static_cast<float>(img.width() - 1);
  const float ymax = static_cast<float>(img.height() - 1);
  x = x < 0.0f ? 0.0f : (x > xmax ? xmax : x);
  y = y < 0.0f ? 0.0f : (y > ymax ? ymax : y);
  return img.Bilinear(x, y);
}

namespace {

// log2 for x >= 1, exact at powers of two and linear in between (exponent + mantissa − 1):
// continuous and monotonic, which is all the level blend needs, and much cheaper than log2f.
float FastLog2(float x) {
  uint32_t bits;
  std::memcpy(&bits, &x, sizeof(bits));
  const int exponent = static_cast<int>((bits >> 23) & 0xff) - 127;
  bits = (bits & 0x007fffffu) | 0x3f800000u;  // mantissa in [1, 2)
  float mantissa;
  std::memcpy(&mantissa, &bits, sizeof(bits));
  return static_cast<float>(exponent) + (mantissa - 1.0f);
}

}  // namespace

float MipTexture::Sample(float u, float v, float footprint_texels) const {
  if (!(footprint_texels > 1.0f)) return SampleLevel(0, u, v);
  const float lod = footprint_texels < 1e30f ? FastLog2(footprint_texels) : 100.0f;
  const int last = num_levels() - 1;
  if (lod >= static_cast<float>(last)) return SampleLevel(last, u, v);
  const int l0 = static_cast<int>(lod);
  const float f = lod - static_cast<float>(l0);
  const float a = SampleLevel(l0, u, v);
  const float b = SampleLevel(l0 + 1, u, v);
  return a + f * (b - a);
}

namespace {

// Value noise with lattice spacing `spacing` texels, smoothstep-interpolated, values ~U(−1, 1),
// added into `out` scaled by `amplitude`.
void AddValueNoise(int spacing, float amplitude, Rng* rng, ImageF* out) {
  const int w = out->width(), h = out->height();
  const int gw = w / spacing + 3, gh = h / spacing + 3;
  std::vector<float> grid(static_cast<size_t>(gw) * gh);
  for (float& g : grid) g = static_cast<float>(rng->Uniform(-1.0, 1.0));
  std::vector<int> ix(w);
  std::vector<float> fx(w);
  const float inv = 1.0f / static_cast<float>(spacing);
  for (int x = 0; x < w; ++x) {
    const float gx = static_cast<float>(x) * inv;
    ix[x] = static_cast<int>(gx);
    const float t = gx - static_cast<float>(ix[x]);
    fx[x] = t * t * (3.0f - 2.0f * t);
  }
  for (int y = 0; y < h; ++y) {
    const float gy = static_cast<float>(y) * inv;
    const int iy = static_cast<int>(gy);
    float ty = gy - static_cast<float>(iy);
    ty = ty * ty * (3.0f - 2.0f * ty);
    const float* g0 = grid.data() + static_cast<size_t>(iy) * gw;
    const float* g1 = g0 + gw;
    float* o = out->row(y);
    for (int x = 0; x < w; ++x) {
      const int i = ix[x];
      const float top = g0[i] + fx[x] * (g0[i + 1] - g0[i]);
      const float bot = g1[i] + fx[x] * (g1[i + 1] - g1[i]);
      o[x] += amplitude * (top + ty * (bot - top));
    }
  }
}

// Paints one shape with coverage-based antialiasing (one-texel soft edge). `kind` 0 = disc,
// 1 = rotated rectangle.
void PaintShape(int kind, double cx, double cy, double rx, double ry, double angle, float value,
                ImageF* img) {
  const double reach = std::max(rx, ry) * (kind == 0 ? 1.0 : 1.4143) + 1.0;
  const int x0 = std::max(0, static_cast<int>(std::floor(cx - reach)));
  const int x1 = std::min(img->width() - 1, static_cast<int>(std::ceil(cx + reach)));
  const int y0 = std::max(0, static_cast<int>(std::floor(cy - reach)));
  const int y1 = std::min(img->height() - 1, static_cast<int>(std::ceil(cy + reach)));
  const double c = std::cos(angle), s = std::sin(angle);
  for (int y = y0; y <= y1; ++y) {
    float* o = img->row(y);
    for (int x = x0; x <= x1; ++x) {
      const double dx = x - cx, dy = y - cy;
      double dist;  // signed distance to the outline in texels (negative inside)
      if (kind == 0) {
        dist = std::sqrt(dx * dx + dy * dy) - rx;
      } else {
        const double lx = std::abs(c * dx + s * dy) - rx;
        const double ly = std::abs(-s * dx + c * dy) - ry;
        dist = std::max(lx, ly);
      }
      const double alpha = std::clamp(0.5 - dist, 0.0, 1.0);
      if (alpha > 0.0) o[x] += static_cast<float>(alpha) * (value - o[x]);
    }
  }
}

// Size from p(r) ∝ r⁻³ on [lo, hi] by inverting the CDF (the scale-invariant dead-leaves law).
double PowerLawRadius(double lo, double hi, double u) {
  const double a = 1.0 / (lo * lo), b = 1.0 / (hi * hi);
  return 1.0 / std::sqrt(a - u * (a - b));
}

}  // namespace

ImageF GenerateTexture(int width, int height, double texels_per_m, uint64_t seed,
                       const TextureStyle& style) {
  RSSLAM_CHECK(width >= 2 && height >= 2 && texels_per_m > 0);
  Rng rng(seed);
  const double area = static_cast<double>(width) * height;

  // Dead-leaves layer: feature radii from ~1 cm to ~0.6 m.
  ImageF leaves(width, height, static_cast<float>(style.mean));
  const double r_lo = std::max(1.5, 0.012 * texels_per_m);
  const double r_hi = std::max(2.0 * r_lo, 0.6 * texels_per_m);
  if (!style.low_texture) {
    double painted = 0.0;
    while (painted < 2.5 * area) {
      const double r = PowerLawRadius(r_lo, r_hi, rng.Uniform());
      const int kind = rng.Uniform() < 0.45 ? 0 : 1;
      const double aspect = kind == 0 ? 1.0 : rng.Uniform(0.25, 1.0);
      const double cx = rng.Uniform(-r, width + r), cy = rng.Uniform(-r, height + r);
      const double angle = rng.Uniform() < 0.5 ? 0.0 : rng.Uniform(0.0, 3.14159);
      // Contrast of each leaf varies: many faint ones, some strong.
      const double spread = rng.Uniform() < 0.3 ? 100.0 : 40.0;
      const float value = static_cast<float>(style.mean + spread * rng.Uniform(-1.0, 1.0));
      PaintShape(kind, cx, cy, r, r * aspect, angle, value, &leaves);
      painted += 4.0 * r * r * aspect;
    }
  }

  // Multi-octave value noise, 2 texels to 2 m; per-octave amplitude grows slowly with the scale
  // (roughly the 1/f amplitude spectrum of natural images).
  ImageF noise(width, height, 0.0f);
  for (int spacing = 2; spacing <= std::max(4, static_cast<int>(2.0 * texels_per_m));
       spacing *= 2) {
    const float amplitude = 9.0f * std::pow(static_cast<float>(spacing), 0.2f);
    AddValueNoise(spacing, amplitude, &rng, &noise);
  }

  ImageF out(width, height);
  const float k_leaves = style.low_texture ? 0.0f : 0.75f;
  const float k_noise = style.low_texture ? 0.06f : 0.55f;
  const float mean = static_cast<float>(style.mean);
  const float contrast = static_cast<float>(style.contrast);
  for (int y = 0; y < height; ++y) {
    const float* l = leaves.row(y);
    const float* n = noise.row(y);
    float* o = out.row(y);
    for (int x = 0; x < width; ++x) {
      o[x] = mean + contrast * (k_leaves * (l[x] - mean) + k_noise * n[x]);
    }
  }

  // Near-uniform framed patches (posters, boards): real rooms have low-texture regions.
  for (int p = 0; p < style.plain_patches; ++p) {
    const double hw = rng.Uniform(0.25, 0.6) * texels_per_m;
    const double hh = rng.Uniform(0.2, 0.45) * texels_per_m;
    const double cx = rng.Uniform(hw, std::max(hw + 1.0, width - hw));
    const double cy = rng.Uniform(hh, std::max(hh + 1.0, height - hh));
    const float frame = static_cast<float>(rng.Uniform(20.0, 70.0));
    const float fill = static_cast<float>(rng.Uniform(150.0, 225.0));
    const double border = std::max(1.5, 0.02 * texels_per_m);
    PaintShape(1, cx, cy, hw + border, hh + border, 0.0, frame, &out);
    PaintShape(1, cx, cy, hw, hh, 0.0, fill, &out);
  }
  for (int y = 0; y < height; ++y) {
    float* o = out.row(y);
    for (int x = 0; x < width; ++x) o[x] = std::clamp(o[x], 4.0f, 251.0f);
  }
  return out;
}

namespace {

// Splits [0, length) into pieces of lo..hi texels (the last one takes the remainder).
std::vector<int> Cuts(int length, double lo, double hi, Rng* rng) {
  std::vector<int> cuts{0};
  while (cuts.back() < length) {
    const int next = cuts.back() + std::max(1, static_cast<int>(rng->Uniform(lo, hi)));
    cuts.push_back(length - next < 0.5 * lo ? length : std::min(next, length));
  }
  return cuts;
}

float MeanOf(const ImageF& img) {
  double sum = 0;
  for (int y = 0; y < img.height(); ++y) {
    const float* r = img.row(y);
    for (int x = 0; x < img.width(); ++x) sum += r[x];
  }
  return static_cast<float>(sum / (static_cast<double>(img.width()) * img.height()));
}

}  // namespace

ImageF PhotoMosaic(int width, int height, double texels_per_m, uint64_t seed,
                   const std::vector<MipTexture>& photos, const TextureStyle& style) {
  RSSLAM_CHECK(width >= 2 && height >= 2 && texels_per_m > 0 && !photos.empty());
  Rng rng(seed);
  std::vector<float> means;
  for (const MipTexture& p : photos) means.push_back(MeanOf(p.level(0)));
  const std::vector<int> xs = Cuts(width, 0.6 * texels_per_m, 1.4 * texels_per_m, &rng);
  const std::vector<int> ys = Cuts(height, 0.6 * texels_per_m, 1.4 * texels_per_m, &rng);
  ImageF out(width, height);
  const float mean = static_cast<float>(style.mean);
  const float contrast = static_cast<float>(style.contrast);
  const int n = static_cast<int>(photos.size());
  std::vector<int> above(xs.size(), -1);  // the photo of each column's cell in the row above
  for (size_t cy = 0; cy + 1 < ys.size(); ++cy) {
    int left = -1;
    for (size_t cx = 0; cx + 1 < xs.size(); ++cx) {
      // Not the photo of the cell to the left or above (where there are enough photos): the
      // same picture twice side by side is rare on a real wall.
      int k = rng.UniformInt(0, n - 1);
      for (int tries = 0; tries < 8 && n > 2 && (k == left || k == above[cx]); ++tries)
        k = rng.UniformInt(0, n - 1);
      left = above[cx] = k;
      const MipTexture& photo = photos[k];
      const int w = xs[cx + 1] - xs[cx], h = ys[cy + 1] - ys[cy];
      // Photo pixels per texel: a random 40–100 % of the photo covers the cell (more variety
      // than 8 photos give whole); the rest is cropped at random.
      const double s = rng.Uniform(0.4, 1.0) * std::min(static_cast<double>(photo.width()) / w,
                                                        static_cast<double>(photo.height()) / h);
      const double ox = rng.Uniform(0.0, photo.width() - s * w);
      const double oy = rng.Uniform(0.0, photo.height() - s * h);
      const bool mirror = rng.Uniform() < 0.5;
      for (int y = 0; y < h; ++y) {
        float* o = out.row(ys[cy] + y) + xs[cx];
        const float v = static_cast<float>(oy + (y + 0.5) * s - 0.5);
        for (int x = 0; x < w; ++x) {
          const int xm = mirror ? w - 1 - x : x;
          const float u = static_cast<float>(ox + (xm + 0.5) * s - 0.5);
          const float p = photo.Sample(u, v, static_cast<float>(s));
          o[x] = std::clamp(mean + contrast * (p - means[k]), 4.0f, 251.0f);
        }
      }
    }
  }
  return out;
}

}  // namespace rsslam::sim

// Textures of the synthetic scenes: procedural grey images with natural-image statistics and
// mip-mapped trilinear lookup, so a surface seen from far away is pre-filtered to the pixel
// footprint instead of aliasing (aliasing shimmer would fool a direct photometric method).
#pragma once

#include <cstdint>
#include <vector>

#include "rsslam/image/image.h"

namespace rsslam::sim {

// A grey texture with its mip chain (2×2 box averaging, as image/'s pyramid). Texel (0, 0)'s
// centre is at level-0 coordinate (0, 0); lookups outside the texture clamp to the edge.
class MipTexture {
 public:
  MipTexture() = default;
  explicit MipTexture(ImageF level0);

  // Trilinear lookup at level-0 texel coordinates (u, v); `footprint_texels` is the side of the
  // pixel's footprint in level-0 texels (<= 1 means magnification: plain bilinear).
  float Sample(float u, float v, float footprint_texels) const;

  int width() const { return levels_.empty() ? 0 : levels_[0].width(); }
  int height() const { return levels_.empty() ? 0 : levels_[0].height(); }
  int num_levels() const { return static_cast<int>(levels_.size()); }
  const ImageF& level(int l) const { return levels_[l]; }

 private:
  float SampleLevel(int l, float u, float v) const;
  std::vector<ImageF> levels_;
};

// How a generated texture looks.
struct TextureStyle {
  double mean = 128.0;       // grey level the texture is centred on
  double contrast = 1.0;     // 1 = full natural contrast; ~0.3 = dull (ceilings)
  bool low_texture = false;  // almost uniform (painted wall, whiteboard): tests weak gradients
  int plain_patches = 0;     // near-uniform framed rectangles (posters, boards) painted on top
};

// A `width`×`height` texture at `texels_per_m` (sets the physical scale of features: from ~1 cm
// to ~1 m), from `seed`. Natural-image statistics at several scales: a dead-leaves layer of
// occluding discs and rectangles with power-law sizes (p(r) ∝ r⁻³, scale invariant, sharp edges of
// random contrast) blended with multi-octave value noise; edges are drawn with one-texel
// antialiasing. Values in [0, 255].
ImageF GenerateTexture(int width, int height, double texels_per_m, uint64_t seed,
                       const TextureStyle& style);

// A `width`×`height` texture at `texels_per_m` tiled with photographs, as posters or tiles
// cover a wall: cells of 0.6–1.4 m, each a photo drawn from `photos` (seeded) scaled to cover
// it (a random crop of 40–100 % of it, randomly mirrored), mip-filtered to the cell's scale, its
// grey levels moved to the style's mean and scaled by its contrast. Values in [4, 251].
ImageF PhotoMosaic(int width, int height, double texels_per_m, uint64_t seed,
                   const std::vector<MipTexture>& photos, const TextureStyle& style);

}  // namespace rsslam::sim

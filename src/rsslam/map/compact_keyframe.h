// A keyframe outside the active map, in compact form: its image and depth map without loss, in a
// fraction of the memory (sizes in docs/speed.md), so that restoring it for a relocalisation or a
// loop constraint gives the same results as never compacting it.
//   depth  a bit per pixel says whether any of the pixel's depth fields is non-zero; those pixels
//          alone keep every field (inverse depth, variance, regularised inverse depth, valid,
//          validity, blacklist, stereo skip): a semi-dense map leaves most pixels untouched;
//   image  level 0 at 8 bits where it holds whole grey levels in [0, 255] (an unrectified 8-bit
//          input), else as floats; the pyramid is rebuilt from it, the gradients are not kept.
// The pose, row motion and frame id stay with the keyframe's slot.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "rsslam/map/keyframe.h"

namespace rsslam {

struct CompactKeyframe {
  int width = 0, height = 0;
  int num_levels = 0;               // of the pyramid RestoreInto rebuilds
  std::vector<uint64_t> has_state;  // bit i: pixel i (row-major) has a non-zero depth field
  // Per pixel with state, in pixel order.
  std::vector<float> idepth, idepth_var, idepth_smoothed;
  std::vector<uint8_t> valid, validity, stereo_skip;
  std::vector<int8_t> blacklist;
  bool image_8bit = true;
  std::vector<uint8_t> image8;
  std::vector<float> image_f;

  size_t num_states() const { return valid.size(); }
  bool HasState(size_t i) const { return (has_state[i >> 6] >> (i & 63)) & 1u; }
  size_t MemoryBytes() const;
  float Intensity(size_t i) const {  // level-0 grey value of pixel i
    return image_8bit ? static_cast<float>(image8[i]) : image_f[i];
  }

  // The keyframe's image and depth (frame id, time, camera, pose and rows are not kept).
  static CompactKeyframe From(const Keyframe& kf);
  // Into `kf`'s frame pyramid (no gradients) and depth map; the rest of `kf` is left alone.
  void RestoreInto(Keyframe* kf) const;

  // Every field as bytes, and back bit for bit (a keyframe spilled to disk). Parse throws
  // std::runtime_error on bytes that are not a whole compact keyframe.
  std::vector<uint8_t> Serialize() const;
  static CompactKeyframe Parse(const std::vector<uint8_t>& bytes);

  // Calls f(x, y, idepth, idepth_var, validity, intensity) for each valid pixel on every
  // `step`-th row and column, in row-major order.
  template <class F>
  void VisitEstimates(int step, F f) const;
};

template <class F>
void CompactKeyframe::VisitEstimates(int step, F f) const {
  size_t k = 0;  // pixels with state before pixel i
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const size_t i = static_cast<size_t>(y) * width + x;
      if (!HasState(i)) continue;
      if (valid[k] && y % step == 0 && x % step == 0) {
        f(x, y, idepth[k], idepth_var[k], int{validity[k]}, Intensity(i));
      }
      ++k;
    }
  }
}

}  // namespace rsslam

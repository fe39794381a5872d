// Per-keyframe semi-dense inverse-depth map (data only; depth/ fills it, tracking/ reads it).
// Inverse depth is in the keyframe's own scale (normalised to mean 1 when a keyframe is made).
//
// Per pixel, as LSD-SLAM keeps it: the filtered estimate (idepth, idepth_var), whether it is
// usable (valid), how often it was confirmed (validity), how often stereo failed where no
// estimate exists (blacklist, ≤ 0 counts failures) and the regularised value (idepth_smoothed,
// what tracking should prefer; equal to idepth where regularisation did not run) and how many
// frames to skip before searching the pixel again (LSD-SLAM's nextStereoFrameMinID).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace rsslam {

struct DepthMap {
  int width = 0, height = 0;
  std::vector<float> idepth;      // inverse depth per pixel; meaningful where valid[i] != 0
  std::vector<float> idepth_var;  // its variance
  std::vector<uint8_t> valid;     // 1 where the pixel carries a usable estimate

  std::vector<float> idepth_smoothed;  // regularised inverse depth (meaningful where valid)
  std::vector<uint8_t> validity;       // confirmation score: grows with each fused observation
  std::vector<int8_t> blacklist;       // 0 = clean; decremented on failed stereo attempts
  std::vector<uint8_t> stereo_skip;    // frames to wait before the next stereo search here

  void Reset(int w, int h) {
    width = w;
    height = h;
    const size_t n = static_cast<size_t>(w) * h;
    idepth.assign(n, 0.0f);
    idepth_var.assign(n, 0.0f);
    valid.assign(n, 0);
    idepth_smoothed.assign(n, 0.0f);
    validity.assign(n, 0);
    blacklist.assign(n, 0);
    stereo_skip.assign(n, 0);
  }
  int index(int x, int y) const { return y * width + x; }
  size_t size() const { return idepth.size(); }

  // Heap bytes held by the per-pixel arrays.
  size_t MemoryBytes() const {
    return idepth.capacity() * sizeof(float) + idepth_var.capacity() * sizeof(float) +
           valid.capacity() + idepth_smoothed.capacity() * sizeof(float) + validity.capacity() +
           blacklist.capacity() + stereo_skip.capacity();
  }
};

}  // namespace rsslam

#include "rsslam/depth/init.h"

#include <random>

#include "rsslam/image/gradient.h"

namespace rsslam::depth {

namespace {
// Uniform in [0, 1) from the top 24 bits: same numbers on every platform (the std distributions
// are implementation-defined).
float Uniform01(std::mt19937_64& rng) {
  return static_cast<float>(rng() >> 40) * (1.0f / 16777216.0f);
}

bool IsCandidate(const Frame& f, int x, int y, float min_g2) {
  return GradientNorm2At(f.image(0), x, y) >= min_g2;
}
}  // namespace

void InitRandomDepth(uint64_t seed, const InitOptions& o, float min_gradient, Keyframe* kf) {
  const ImageF& im = kf->frame.image(0);
  DepthMap& dm = kf->depth;
  dm.Reset(im.width(), im.height());
  std::mt19937_64 rng(seed);
  const float min_g2 = min_gradient * min_gradient;
  for (int y = 0; y < dm.height; ++y) {
    for (int x = 0; x < dm.width; ++x) {
      const float u = Uniform01(rng);  // drawn for every pixel: the map depends on seed only
      if (!IsCandidate(kf->frame, x, y, min_g2)) continue;
      const int i = dm.index(x, y);
      dm.valid[i] = 1;
      dm.idepth[i] = dm.idepth_smoothed[i] = o.random_min + (o.random_max - o.random_min) * u;
      dm.idepth_var[i] = o.random_var;
      dm.validity[i] = o.initial_validity;
    }
  }
}

void InitDepthFromGroundTruth(const ImageF& z_depth, double depth_unit, const InitOptions& o,
                              float min_gradient, Keyframe* kf) {
  const ImageF& im = kf->frame.image(0);
  RSSLAM_CHECK(z_depth.SameSize(im) && depth_unit > 0);
  DepthMap& dm = kf->depth;
  dm.Reset(im.width(), im.height());
  const float min_g2 = min_gradient * min_gradient;
  for (int y = 0; y < dm.height; ++y) {
    for (int x = 0; x < dm.width; ++x) {
      const float z = z_depth(x, y);
      if (!(z > 0) || !IsCandidate(kf->frame, x, y, min_g2)) continue;
      const int i = dm.index(x, y);
      dm.valid[i] = 1;
      dm.idepth[i] = dm.idepth_smoothed[i] = static_cast<float>(depth_unit / z);
      dm.idepth_var[i] = o.ground_truth_var;
      dm.validity[i] = o.initial_validity;
    }
  }
}

}  // namespace rsslam::depth

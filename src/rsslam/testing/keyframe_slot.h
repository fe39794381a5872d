// A keyframe slot for the store's and the graph stage's tests: keyframe `id`, replaced as the
// current one, with a grey ramp that tells it apart and an inverse depth on every 7th pixel from
// index `id` (0.5 + 0.01 id, variance 1e-3).
#pragma once

#include <memory>

#include "rsslam/system/keyframe_store.h"

namespace rsslam::system::testing {

inline std::unique_ptr<KeyframeSlot> RetiredSlot(int id, int width = 40, int height = 30) {
  auto slot = std::make_unique<KeyframeSlot>();
  slot->id = id;
  slot->retired = true;
  ImageF image(width, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) image(x, y) = static_cast<float>((x * 5 + y * 3 + id) % 256);
  const PinholeCamera camera = PinholeCamera::Centred(width, height, 0.8 * width);
  slot->kf.frame = Frame::Build(id, 0.1 * id, image, camera, 2);
  slot->kf.depth.Reset(width, height);
  for (int i = id; i < width * height; i += 7) {
    slot->kf.depth.valid[i] = 1;
    slot->kf.depth.idepth[i] = 0.5f + 0.01f * id;
    slot->kf.depth.idepth_var[i] = 1e-3f;
  }
  return slot;
}

}  // namespace rsslam::system::testing

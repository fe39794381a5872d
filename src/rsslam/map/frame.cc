#include "rsslam/map/frame.h"

namespace rsslam {

Frame Frame::Build(int id, double timestamp_s, const ImageF& image, const PinholeCamera& camera,
                   int num_levels, bool gradients) {
  RSSLAM_CHECK(image.width() == camera.width && image.height() == camera.height);
  Frame f;
  f.id = id;
  f.timestamp_s = timestamp_s;
  f.camera = camera;
  f.pyramid = ImagePyramid::Build(image, num_levels);
  if (!gradients) return f;
  f.gx.resize(num_levels);
  f.gy.resize(num_levels);
  for (int l = 0; l < num_levels; ++l) Gradients(f.pyramid.levels[l], &f.gx[l], &f.gy[l]);
  return f;
}

size_t Frame::MemoryBytes() const {
  size_t bytes = 0;
  auto add = [&bytes](const ImageF& im) {
    bytes += static_cast<size_t>(im.stride()) * im.height() * sizeof(float);
  };
  for (const ImageF& im : pyramid.levels) add(im);
  for (const ImageF& im : gx) add(im);
  for (const ImageF& im : gy) add(im);
  return bytes;
}

}  // namespace rsslam

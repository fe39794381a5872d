#include "rsslam/image/image.h"

namespace rsslam {

ImageF Downsample2x2(const ImageF& in) {
  ImageF out(in.width() / 2, in.height() / 2);
  for (int y = 0; y < out.height(); ++y) {
    const float* a = in.row(2 * y);
    const float* b = in.row(2 * y + 1);
    float* o = out.row(y);
    for (int x = 0; x < out.width(); ++x) {
      o[x] = 0.25f * (a[2 * x] + a[2 * x + 1] + b[2 * x] + b[2 * x + 1]);
    }
  }
  return out;
}

void Gradients(const ImageF& in, ImageF* gx, ImageF* gy) {
  const int w = in.width(), h = in.height();
  gx->Reset(w, h);
  gy->Reset(w, h);
  if (w < 2 || h < 2) return;
  for (int y = 0; y < h; ++y) {
    const float* r = in.row(y);
    const float* up = in.row(y > 0 ? y - 1 : y);
    const float* dn = in.row(y < h - 1 ? y + 1 : y);
    const float yscale = (y > 0 && y < h - 1) ? 0.5f : 1.0f;
    float* ox = gx->row(y);
    float* oy = gy->row(y);
    ox[0] = r[1] - r[0];
    for (int x = 1; x < w - 1; ++x) ox[x] = 0.5f * (r[x + 1] - r[x - 1]);
    ox[w - 1] = r[w - 1] - r[w - 2];
    for (int x = 0; x < w; ++x) oy[x] = yscale * (dn[x] - up[x]);
  }
}

ImageF GradientMagnitude(const ImageF& in) {
  ImageF gx, gy;
  Gradients(in, &gx, &gy);
  ImageF out(in.width(), in.height());
  for (int y = 0; y < in.height(); ++y) {
    for (int x = 0; x < in.width(); ++x) {
      out(x, y) = std::sqrt(gx(x, y) * gx(x, y) + gy(x, y) * gy(x, y));
    }
  }
  return out;
}

ImagePyramid ImagePyramid::Build(const ImageF& level0, int num_levels) {
  RSSLAM_CHECK(num_levels >= 1);
  ImagePyramid p;
  p.levels.reserve(num_levels);
  p.levels.push_back(level0);
  for (int l = 1; l < num_levels; ++l) p.levels.push_back(Downsample2x2(p.levels.back()));
  return p;
}

}  // namespace rsslam

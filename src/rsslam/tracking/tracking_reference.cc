#include "rsslam/tracking/tracking_reference.h"

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "rsslam/util/error.h"

namespace rsslam {

void TrackingReference::Options::Check() const { CheckOptionRanges(*this, "reference."); }

namespace {

// One level's inverse depth as the points need it (a DepthMap without the mapping state: level
// 0 points into the keyframe's map, coarser levels own their arrays).
struct LevelDepth {
  LevelDepth() = default;
  LevelDepth(const LevelDepth&) = delete;  // the pointers would point into the original
  LevelDepth& operator=(const LevelDepth&) = delete;
  LevelDepth(LevelDepth&&) = default;  // a moved vector keeps its buffer
  LevelDepth& operator=(LevelDepth&&) = default;

  int width = 0, height = 0;
  const float* idepth = nullptr;
  const float* idepth_var = nullptr;
  const uint8_t* valid = nullptr;
  std::vector<float> own_idepth, own_idepth_var;  // coarser levels (and a smoothed level 0)
  std::vector<uint8_t> own_valid;

  bool Usable(int i) const {  // as UsableIdepth; without branches, so that scans vectorise
    const float d = idepth[i], v = idepth_var[i];
    return (valid[i] != 0) & (d > 0.0f) & (v > 0.0f) & (d < 1e30f) & (v < 1e30f);
  }
};

// Level 0: the map itself, with idepth replaced by idepth_smoothed where that is positive and
// finite (when asked for and present). Only that one array is copied.
LevelDepth FinestLevel(const DepthMap& in, bool use_smoothed) {
  LevelDepth out;
  out.width = in.width;
  out.height = in.height;
  out.idepth = in.idepth.data();
  out.idepth_var = in.idepth_var.data();
  out.valid = in.valid.data();
  if (use_smoothed && in.idepth_smoothed.size() == in.idepth.size()) {
    out.own_idepth.resize(in.idepth.size());
    const float* smoothed = in.idepth_smoothed.data();
    const float* raw = in.idepth.data();
    float* o = out.own_idepth.data();
    for (size_t i = 0; i < in.idepth.size(); ++i) {
      const float d = smoothed[i], r = raw[i];  // both loaded: the select vectorises
      o[i] = ((d > 0.0f) & (d < 1e30f)) ? d : r;
    }
    out.idepth = out.own_idepth.data();
  }
  return out;
}

// DownsampleDepth (depth_pyramid.h) on the three arrays the points use, with the same arithmetic
// (so the same values bit for bit).
LevelDepth Downsample(const LevelDepth& in) {
  LevelDepth out;
  out.width = in.width / 2;
  out.height = in.height / 2;
  const size_t n = static_cast<size_t>(out.width) * out.height;
  out.own_idepth.assign(n, 0.0f);
  out.own_idepth_var.assign(n, 0.0f);
  out.own_valid.assign(n, 0);
  for (int y = 0; y < out.height; ++y) {
    for (int x = 0; x < out.width; ++x) {
      double sum_w = 0.0, sum_wd = 0.0;
      for (int dy = 0; dy < 2; ++dy) {
        for (int dx = 0; dx < 2; ++dx) {
          const int i = (2 * y + dy) * in.width + 2 * x + dx;
          if (!in.Usable(i)) continue;
          const double w = 1.0 / in.idepth_var[i];
          sum_w += w;
          sum_wd += w * in.idepth[i];
        }
      }
      if (sum_w > 0.0) {
        const int o = y * out.width + x;
        out.own_idepth[o] = static_cast<float>(sum_wd / sum_w);
        out.own_idepth_var[o] = static_cast<float>(1.0 / sum_w);
        out.own_valid[o] = 1;
      }
    }
  }
  out.idepth = out.own_idepth.data();
  out.idepth_var = out.own_idepth_var.data();
  out.valid = out.own_valid.data();
  return out;
}

// The points of one level: the usable pixels in row-major order, with the image's grey value and
// its central-difference gradient there (the values Gradients() gives, computed at the points
// only: a semi-dense map uses a fraction of the pixels).
// `rows`: the level's row cameras (map/keyframe_rows.h).
void FillLevel(const ImageF& img, const LevelDepth& dm, const KeyframeRows& rows,
               TrackingReferenceLevel* lv) {
  // The usable mask in one vectorisable pass, then compacted eight pixels at a time: a
  // semi-dense map leaves most groups of eight empty.
  const int n = dm.width * dm.height;
  std::vector<uint8_t> usable(static_cast<size_t>(n) + 8, 0);
  for (int i = 0; i < n; ++i) usable[i] = dm.Usable(i) ? 1 : 0;
  std::vector<int> pixels(static_cast<size_t>(n) + 8);
  int count = 0;
  for (int i0 = 0; i0 < n; i0 += 8) {
    uint64_t group;
    std::memcpy(&group, &usable[i0], sizeof(group));
    if (group == 0) continue;
    for (int i = i0; i < i0 + 8; ++i) {  // the mask's padding is 0: no pixel past n counts
      pixels[count] = i;
      count += usable[i];
    }
  }
  const size_t padded = PadToLanes(count);
  // Padding points sit at z = 1 on the optical axis with zero weightable content; the trackers
  // never read past num_points, the padding only keeps vector loads in bounds.
  for (AlignedFloats* a :
       {&lv->x, &lv->y, &lv->idepth_var, &lv->intensity, &lv->grad_x, &lv->grad_y}) {
    a->assign(padded, 0.0f);
  }
  lv->z.assign(padded, 1.0f);
  lv->idepth.assign(padded, 1.0f);
  lv->num_points = count;
  float* px = lv->x.data();
  float* py = lv->y.data();
  float* pz = lv->z.data();
  float* pd = lv->idepth.data();
  float* pv = lv->idepth_var.data();
  float* pi = lv->intensity.data();
  float* pgx = lv->grad_x.data();
  float* pgy = lv->grad_y.data();
  const float ifx = static_cast<float>(1.0 / lv->camera.fx);
  const float ify = static_cast<float>(1.0 / lv->camera.fy);
  const float cx = static_cast<float>(lv->camera.cx), cy = static_cast<float>(lv->camera.cy);
  const int w = img.width(), h = img.height();
  const bool moving = rows.moving();
  for (int k = 0; k < count; ++k) {
    const int i = pixels[k];
    const int y = i / dm.width, x = i - y * dm.width;
    const float d = dm.idepth[i];
    if (moving) {
      const Vec3 p = rows.BackProject(x, y, d);  // R2
      px[k] = static_cast<float>(p.x());
      py[k] = static_cast<float>(p.y());
      pz[k] = static_cast<float>(p.z());
    } else {
      const float z = 1.0f / d;
      px[k] = (x - cx) * ifx * z;
      py[k] = (y - cy) * ify * z;
      pz[k] = z;
    }
    pd[k] = d;
    pv[k] = dm.idepth_var[i];
    const float* r = img.row(y);
    pi[k] = r[x];
    // As Gradients(): central differences inside, one-sided at the border.
    float gx = 0.0f, gy = 0.0f;
    if (w >= 2 && h >= 2) {
      gx = x == 0 ? r[1] - r[0] : x == w - 1 ? r[w - 1] - r[w - 2] : 0.5f * (r[x + 1] - r[x - 1]);
      const float* up = img.row(y > 0 ? y - 1 : y);
      const float* dn = img.row(y < h - 1 ? y + 1 : y);
      const float yscale = (y > 0 && y < h - 1) ? 0.5f : 1.0f;
      gy = yscale * (dn[x] - up[x]);
    }
    pgx[k] = gx;
    pgy[k] = gy;
  }
}

}  // namespace

TrackingReference TrackingReference::Build(const Keyframe& keyframe, const Options& options) {
  if (keyframe.frame.num_levels() >= options.num_levels || keyframe.frame.num_levels() == 0) {
    return Build(keyframe.frame.pyramid, keyframe.depth, keyframe.frame.camera, options,
                 keyframe.rows);
  }
  return Build(keyframe.frame.image(0), keyframe.depth, keyframe.frame.camera, options,
               keyframe.rows);
}

TrackingReference TrackingReference::Build(const ImageF& image, const DepthMap& depth,
                                           const PinholeCamera& camera, const Options& options,
                                           const KeyframeRowMotion& rows) {
  options.Check();
  return Build(ImagePyramid::Build(image, options.num_levels), depth, camera, options, rows);
}

TrackingReference TrackingReference::Build(const ImagePyramid& images, const DepthMap& depth,
                                           const PinholeCamera& camera, const Options& options,
                                           const KeyframeRowMotion& rows) {
  options.Check();
  if (const std::string p = camera.Problem(); !p.empty()) {
    throw InputError("", 0, "tracking reference: camera: " + p);
  }
  const ImageF* image = images.levels.empty() ? nullptr : &images.levels[0];
  if (image == nullptr || image->width() != camera.width || image->height() != camera.height ||
      depth.width != camera.width || depth.height != camera.height ||
      depth.idepth.size() != static_cast<size_t>(depth.width) * depth.height ||
      depth.idepth_var.size() != depth.idepth.size() || depth.valid.size() != depth.idepth.size()) {
    throw InputError("", 0,
                     "tracking reference: image, depth map and camera must have the same size "
                     "(image " +
                         std::to_string(image ? image->width() : 0) + "x" +
                         std::to_string(image ? image->height() : 0) + ", depth " +
                         std::to_string(depth.width) + "x" + std::to_string(depth.height) +
                         ", camera " + std::to_string(camera.width) + "x" +
                         std::to_string(camera.height) + ")");
  }
  if ((camera.width >> (options.num_levels - 1)) < 4 ||
      (camera.height >> (options.num_levels - 1)) < 4) {
    throw InputError("", 0,
                     "tracking reference: image too small for " +
                         std::to_string(options.num_levels) + " pyramid levels");
  }
  if (static_cast<int>(images.levels.size()) < options.num_levels) {
    throw InputError("", 0,
                     "tracking reference: image pyramid has " +
                         std::to_string(images.levels.size()) + " levels, " +
                         std::to_string(options.num_levels) + " needed");
  }

  TrackingReference ref;
  ref.levels_.resize(options.num_levels);
  LevelDepth dm = FinestLevel(depth, options.use_smoothed_idepth);
  for (int l = 0; l < options.num_levels; ++l) {
    if (l > 0) dm = Downsample(dm);
    TrackingReferenceLevel& lv = ref.levels_[l];
    lv.camera = camera.AtLevel(l);
    RSSLAM_CHECK(images.levels[l].width() == dm.width && images.levels[l].height() == dm.height);
    FillLevel(images.levels[l], dm, KeyframeRows(rows, camera, lv.camera), &lv);
  }
  return ref;
}

TrackingReference TrackingReference::Build(const ImageF& image, const DepthMap& depth,
                                           const PinholeCamera& camera) {
  return Build(image, depth, camera, Options());
}

size_t TrackingReference::MemoryBytes() const {
  size_t bytes = levels_.capacity() * sizeof(TrackingReferenceLevel);
  for (const TrackingReferenceLevel& lv : levels_) {
    for (const AlignedFloats* a :
         {&lv.x, &lv.y, &lv.z, &lv.idepth, &lv.idepth_var, &lv.intensity, &lv.grad_x, &lv.grad_y}) {
      bytes += a->capacity() * sizeof(float);
    }
  }
  return bytes;
}

}  // namespace rsslam

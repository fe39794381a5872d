#include "rsslam/camera/undistorter.h"

#include <algorithm>
#include <cmath>

#include "rsslam/util/error.h"

namespace rsslam {
namespace {

struct Rect {
  double x0, x1, y0, y1;  // normalised-plane bounds
};

bool SeesInput(const CameraModel& cam, double x, double y) {
  const std::optional<Vec2> px = cam.Project(Vec3(x, y, 1.0));
  return px && cam.InImage(*px);
}

// Bounding box of the unprojected input border (pixel centres), i.e. of the whole input image;
// std::nullopt when no border pixel unprojects.
std::optional<Rect> UnprojectedBounds(const CameraModel& cam) {
  Rect b{1e300, -1e300, 1e300, -1e300};
  auto add = [&](double u, double v) {
    const std::optional<Vec3> ray = cam.Unproject(Vec2(u, v));
    if (!ray) return;
    b.x0 = std::min(b.x0, ray->x());
    b.x1 = std::max(b.x1, ray->x());
    b.y0 = std::min(b.y0, ray->y());
    b.y1 = std::max(b.y1, ray->y());
  };
  const int w = cam.width(), h = cam.height();
  for (int u = 0; u < w; ++u) {
    add(u, 0);
    add(u, h - 1);
  }
  for (int v = 0; v < h; ++v) {
    add(0, v);
    add(w - 1, v);
  }
  if (!(b.x0 < b.x1 && b.y0 < b.y1)) return std::nullopt;
  return b;
}

// Side s of r (0 left, 1 right, 2 top, 3 bottom) sees the input at every sample.
bool SideValid(const CameraModel& cam, const Rect& r, int side) {
  constexpr int kSamples = 256;
  for (int i = 0; i <= kSamples; ++i) {
    const double s = static_cast<double>(i) / kSamples;
    const double x = side == 0 ? r.x0 : side == 1 ? r.x1 : r.x0 + s * (r.x1 - r.x0);
    const double y = side == 2 ? r.y0 : side == 3 ? r.y1 : r.y0 + s * (r.y1 - r.y0);
    if (!SeesInput(cam, x, y)) return false;
  }
  return true;
}

double& SideRef(Rect& r, int side) {
  return side == 0 ? r.x0 : side == 1 ? r.x1 : side == 2 ? r.y0 : r.y1;
}

// Largest valid rectangle, greedily: every side that sees outside the input moves inwards by a
// small step until all four are valid, then each side is pushed back out by bisection.
std::optional<Rect> CropRect(const CameraModel& cam) {
  const std::optional<Rect> bounds = UnprojectedBounds(cam);
  if (!bounds) return std::nullopt;
  Rect r = *bounds;
  const double step_x = 1e-3 * (r.x1 - r.x0), step_y = 1e-3 * (r.y1 - r.y0);
  bool all_valid = false;
  for (int it = 0; it < 1000 && !all_valid; ++it) {
    all_valid = true;
    for (int side = 0; side < 4; ++side) {
      if (SideValid(cam, r, side)) continue;
      all_valid = false;
      const double step = side < 2 ? step_x : step_y;
      SideRef(r, side) += (side % 2 == 0) ? step : -step;
    }
    if (!(r.x0 < r.x1 && r.y0 < r.y1)) return std::nullopt;
  }
  if (!all_valid) return std::nullopt;
  for (int side = 0; side < 4; ++side) {
    const double step = side < 2 ? step_x : step_y;
    const double inner = SideRef(r, side);
    double lo = 0.0, hi = 1.0;  // fraction of `step` outwards that stays valid
    for (int i = 0; i < 30; ++i) {
      const double mid = 0.5 * (lo + hi);
      SideRef(r, side) = inner + ((side % 2 == 0) ? -mid : mid) * step;
      (SideValid(cam, r, side) ? lo : hi) = mid;
    }
    SideRef(r, side) = inner + ((side % 2 == 0) ? -lo : lo) * step;
  }
  return r;
}

std::optional<PinholeCamera> FitRect(const std::optional<Rect>& rect, int w, int h) {
  if (!rect) return std::nullopt;
  const Rect& r = *rect;
  PinholeCamera k;
  k.width = w;
  k.height = h;
  k.fx = w / (r.x1 - r.x0);
  k.fy = h / (r.y1 - r.y0);
  k.cx = -0.5 - r.x0 * k.fx;
  k.cy = -0.5 - r.y0 * k.fy;
  if (!k.Problem().empty()) return std::nullopt;
  return k;
}

}  // namespace

std::optional<PinholeCamera> ComputeOutputCamera(const CameraModel& input,
                                                 const UndistortOutput& output) {
  const int w = output.width > 0 ? output.width : input.width();
  const int h = output.height > 0 ? output.height : input.height();
  switch (output.mode) {
    case UndistortOutput::Mode::kKeepK: {
      PinholeCamera k = input.pinhole();
      const double sx = static_cast<double>(w) / input.width();
      const double sy = static_cast<double>(h) / input.height();
      k.width = w;
      k.height = h;
      k.fx *= sx;
      k.fy *= sy;
      k.cx = (k.cx + 0.5) * sx - 0.5;
      k.cy = (k.cy + 0.5) * sy - 0.5;
      return k;
    }
    case UndistortOutput::Mode::kExplicit: {
      PinholeCamera k;
      k.width = w;
      k.height = h;
      k.fx = output.fx;
      k.fy = output.fy;
      k.cx = output.cx;
      k.cy = output.cy;
      if (!k.Problem().empty()) return std::nullopt;
      return k;
    }
    case UndistortOutput::Mode::kFull:
      return FitRect(UnprojectedBounds(input), w, h);
    case UndistortOutput::Mode::kCrop:
      return FitRect(CropRect(input), w, h);
  }
  RSSLAM_CHECK(false);
  return std::nullopt;
}

Undistorter::Undistorter(std::shared_ptr<const CameraModel> input, const PinholeCamera& output,
                         const Options& options)
    : input_(std::move(input)), output_(output), options_(options) {
  RSSLAM_CHECK(input_ != nullptr);
  RSSLAM_CHECK_MSG(output_.Problem().empty(), output_.Problem());
  RSSLAM_CHECK(input_->width() >= 2 && input_->height() >= 2);
  const PinholeCamera in_k = input_->pinhole();
  identity_ = input_->type() == CameraModelType::kPinhole && in_k.width == output_.width &&
              in_k.height == output_.height && in_k.fx == output_.fx && in_k.fy == output_.fy &&
              in_k.cx == output_.cx && in_k.cy == output_.cy;

  const int w = output_.width, h = output_.height;
  const int in_w = input_->width(), in_h = input_->height();
  const size_t n = static_cast<size_t>(w) * h;
  index_.assign(n, -1);
  frac_x_.assign(n, 0.0f);
  frac_y_.assign(n, 0.0f);
  map_x_.assign(n, -1.0f);
  map_y_.assign(n, -1.0f);
  valid_mask_.Reset(w, h, 0.0f);
  size_t valid = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      const std::optional<Vec2> p = input_->Project(output_.Unproject(Vec2(x, y)));
      if (!p) continue;
      map_x_[i] = static_cast<float>(p->x());
      map_y_[i] = static_cast<float>(p->y());
      if (!input_->InImage(*p)) continue;
      const int ix = std::min(static_cast<int>(p->x()), in_w - 2);
      const int iy = std::min(static_cast<int>(p->y()), in_h - 2);
      index_[i] = iy * in_w + ix;  // row-major, unpadded: converted to strides in Undistort
      frac_x_[i] = static_cast<float>(p->x() - ix);
      frac_y_[i] = static_cast<float>(p->y() - iy);
      valid_mask_(x, y) = 1.0f;
      ++valid;
    }
  }
  valid_fraction_ = n ? static_cast<double>(valid) / n : 0.0;
}

Vec2 Undistorter::InputPosition(int x, int y) const {
  const size_t i = static_cast<size_t>(y) * output_.width + x;
  return Vec2(map_x_[i], map_y_[i]);
}

void Undistorter::Undistort(const ImageF& in, ImageF* out) const {
  RSSLAM_CHECK_MSG(in.width() == input_->width() && in.height() == input_->height(),
                   "image " << in.width() << 'x' << in.height() << " vs camera " << input_->width()
                            << 'x' << input_->height());
  if (identity_) {
    *out = in;
    return;
  }
  const int w = output_.width, h = output_.height, in_w = input_->width();
  out->Reset(w, h, options_.invalid_value);
  const int stride = in.stride();
  const float* base = in.row(0);
  for (int y = 0; y < h; ++y) {
    float* dst = out->row(y);
    const size_t row0 = static_cast<size_t>(y) * w;
    for (int x = 0; x < w; ++x) {
      const int32_t idx = index_[row0 + x];
      if (idx < 0) continue;
      const float* p = base + static_cast<size_t>(idx / in_w) * stride + idx % in_w;
      const float fx = frac_x_[row0 + x], fy = frac_y_[row0 + x];
      dst[x] = (1 - fy) * ((1 - fx) * p[0] + fx * p[1]) +
               fy * ((1 - fx) * p[stride] + fx * p[stride + 1]);
    }
  }
}

ImageF Undistorter::Undistort(const ImageF& in) const {
  ImageF out;
  Undistort(in, &out);
  return out;
}

}  // namespace rsslam

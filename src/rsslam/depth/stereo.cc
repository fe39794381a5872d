#include "rsslam/depth/stereo.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

namespace rsslam::depth {

StereoGeometry StereoGeometry::Make(const PinholeCamera& camera, const SE3& T_f_kf) {
  StereoGeometry g;
  const Mat3 K = camera.K();
  g.KRKinv = (K * T_f_kf.rotationMatrix() * camera.Kinv()).cast<float>();
  g.Kt = (K * T_f_kf.translation()).cast<float>();
  g.c_kf = (T_f_kf.Inverse().translation()).cast<float>();
  g.fx = static_cast<float>(camera.fx);
  g.fy = static_cast<float>(camera.fy);
  g.cx = static_cast<float>(camera.cx);
  g.cy = static_cast<float>(camera.cy);
  g.width = camera.width;
  g.height = camera.height;
  return g;
}

namespace {

constexpr int kMaxPositions = 256;  // > max_search_px + 1 (Check() caps it at 200)

// Clips the parameter range [s_lo, s_hi] of p + s l to lo ≤ coordinate ≤ hi.
bool ClipSlab(float p, float l, float lo, float hi, float* s_lo, float* s_hi) {
  if (std::abs(l) < 1e-9f) return p >= lo && p <= hi;
  float a = (lo - p) / l, b = (hi - p) / l;
  if (a > b) std::swap(a, b);
  *s_lo = std::max(*s_lo, a);
  *s_hi = std::min(*s_hi, b);
  return *s_lo <= *s_hi;
}

// ImageF::Bilinear, inlined here (it is the inner loop) with the image's data and stride hoisted.
// Same arithmetic, so the same values.
struct Sampler {
  const float* data;
  int stride, width, height;
  explicit Sampler(const ImageF& im)
      : data(im.row(0)), stride(im.stride()), width(im.width()), height(im.height()) {}
#if defined(__GNUC__)
  __attribute__((always_inline))
#endif
  float
  operator()(float x, float y) const {
    int ix = static_cast<int>(x), iy = static_cast<int>(y);
    if (ix >= width - 1) ix = width - 2;
    if (iy >= height - 1) iy = height - 2;
    const float fx = x - ix, fy = y - iy;
    const float* r0 = data + static_cast<ptrdiff_t>(iy) * stride + ix;
    const float* r1 = r0 + stride;
    return (1 - fy) * ((1 - fx) * r0[0] + fx * r0[1]) + fy * ((1 - fx) * r1[0] + fx * r1[1]);
  }
};

// The keyframe pixel's epipolar direction (unit; from the epipole through p, sign fixed by
// KeyframeStep) and its gradient along it.
struct KeyframeLine {
  float ex, ey;
  float g_line, g2;  // gradient along the line, squared gradient norm
};

// False when the epipole is at p or the gradient is too weak or too oblique to the line.
bool MakeKeyframeLine(const StereoGeometry& geo, int x, int y, float gx, float gy,
                      const StereoOptions& o, KeyframeLine* kl) {
  float ex = (x - geo.cx) * geo.c_kf.z() - geo.fx * geo.c_kf.x();
  float ey = (y - geo.cy) * geo.c_kf.z() - geo.fy * geo.c_kf.y();
  const float en = std::sqrt(ex * ex + ey * ey);
  if (!(en > 1e-9f)) return false;
  ex /= en;
  ey /= en;
  const float g_line = gx * ex + gy * ey;
  const float g2 = gx * gx + gy * gy;
  if (std::abs(g_line) < o.min_grad_along_line ||
      g_line * g_line < o.min_grad_line_cos * o.min_grad_line_cos * g2) {
    return false;
  }
  *kl = {ex, ey, g_line, g2};
  return true;
}

// The frame pixel π(a + d b) of inverse depth d.
void Project(const Eigen::Vector3f& a, const Eigen::Vector3f& b, float d, float* u, float* v) {
  const float iz = 1.0f / (a.z() + d * b.z());
  *u = (a.x() + d * b.x()) * iz;
  *v = (a.y() + d * b.y()) * iz;
}

// Keeps the whole interval in front of the frame camera (A_z + d b_z > 0) and d_ref inside it;
// false when nothing of it is left.
bool ClampInterval(const Eigen::Vector3f& A, const Eigen::Vector3f& b, float* d_min, float* d_max,
                   float* d_ref) {
  if (!(A.z() > 0)) return false;
  if (b.z() < 0) *d_max = std::min(*d_max, -0.9f * A.z() / b.z());
  *d_min = std::max(*d_min, 0.0f);
  if (!(*d_max > *d_min)) return false;
  *d_ref = std::clamp(*d_ref, *d_min, *d_max);
  return true;
}

// The searched part of the frame's epipolar line: position s (frame pixels) is
// (uf, vf) + s (lx, ly), for s = s_begin + j, j < n_pos.
struct FrameSegment {
  float uf, vf;  // at d_min
  float lx, ly;  // unit, towards d_max
  float s_begin, s_end;
  int n_pos;
};

// The line from d_min to d_max, cropped to max_search_px (keeping the far end), padded to
// min_search_px and clipped to the image; records its length in obs.
StereoStatus MakeFrameSegment(const Eigen::Vector3f& A, const Eigen::Vector3f& b,
                              const StereoGeometry& geo, float d_min, float d_max,
                              const StereoOptions& o, FrameSegment* seg, StereoObservation* obs) {
  float uf, vf, uc, vc;
  Project(A, b, d_min, &uf, &vf);
  Project(A, b, d_max, &uc, &vc);
  float len = std::sqrt((uc - uf) * (uc - uf) + (vc - vf) * (vc - vf));
  if (!(len > 1e-6f)) return StereoStatus::kNotUsable;
  const float lx = (uc - uf) / len, ly = (vc - vf) / len;
  obs->line_length_px = len;
  float s_begin = 0.0f, s_end = std::min(len, o.max_search_px);
  if (s_end - s_begin < o.min_search_px) {
    const float pad = 0.5f * (o.min_search_px - (s_end - s_begin));
    s_begin -= pad;
    s_end += pad;
  }
  // Centres must keep ±2 samples and their bilinear neighbours inside the frame.
  const float margin = 3.0f;
  if (!ClipSlab(uf, lx, margin, geo.width - 1 - margin, &s_begin, &s_end) ||
      !ClipSlab(vf, ly, margin, geo.height - 1 - margin, &s_begin, &s_end)) {
    return StereoStatus::kOutOfImage;
  }
  const int n_pos =
      std::min(static_cast<int>(std::floor(s_end - s_begin + 1e-3f)) + 1, kMaxPositions);
  // At least one position must be non-adjacent to any best one, or uniqueness is untestable.
  if (n_pos < 4) return StereoStatus::kOutOfImage;
  *seg = {uf, vf, lx, ly, s_begin, s_end, n_pos};
  return StereoStatus::kOk;
}

// Keyframe sample spacing: one frame pixel along the line, mapped back to the keyframe at d_ref
// (ref is the frame pixel at d_ref). Orients kl along the frame's line and gives the step.
bool KeyframeStep(const StereoGeometry& geo, const Eigen::Vector3f& A, const Eigen::Vector3f& b,
                  float d_ref, float u_ref, float v_ref, const FrameSegment& seg,
                  const StereoOptions& o, KeyframeLine* kl, float* sx, float* sy) {
  const Eigen::Vector3f A1 = A + geo.KRKinv.col(0) * kl->ex + geo.KRKinv.col(1) * kl->ey;
  float u1, v1;
  Project(A1, b, d_ref, &u1, &v1);
  float du = u1 - u_ref, dv = v1 - v_ref;
  if (du * seg.lx + dv * seg.ly < 0) {
    kl->ex = -kl->ex;
    kl->ey = -kl->ey;
  }
  const float magnification = std::sqrt(du * du + dv * dv);
  if (magnification < o.min_magnification || magnification > o.max_magnification) return false;
  const float step_kf = 1.0f / magnification;
  *sx = kl->ex * step_kf;
  *sy = kl->ey * step_kf;
  return true;
}

// The keyframe's 5-sample window around (x, y), in the frame's brightness (StereoBrightness: the
// gradient term of eq. 2.20 then has the frame's contrast too), and eq. 2.20's g_p² summed over
// it (the 5-sample SSD averages the intensity noise of its samples).
StereoStatus SampleKeyframe(const ImageF& kf_image, const StereoBrightness& br, int x, int y,
                            float sx, float sy, float kv[5], float* grad_line2) {
  if (!kf_image.InBounds(x - 2 * std::abs(sx), y - 2 * std::abs(sy)) ||
      !kf_image.InBounds(x + 2 * std::abs(sx), y + 2 * std::abs(sy))) {
    return StereoStatus::kOutOfImage;
  }
  const Sampler kf_at(kf_image);
  for (int k = 0; k < 5; ++k)
    kv[k] = br.gain * kf_at(x + (k - 2) * sx, y + (k - 2) * sy) + br.offset;
  // Invalid keyframe pixels (NaN, e.g. outside a rectified image) give no information.
  if (!std::isfinite(kv[0] + kv[1] + kv[2] + kv[3] + kv[4])) return StereoStatus::kNotUsable;
  float g = 0;
  for (int k = 0; k < 4; ++k) g += (kv[k + 1] - kv[k]) * (kv[k + 1] - kv[k]);
  *grad_line2 = g;
  return StereoStatus::kOk;
}

constexpr float kInf = std::numeric_limits<float>::infinity();

// SSD of the 5-sample window centred on each position of the segment (frame samples at unit
// steps). Positions whose window touches an invalid (NaN) frame sample are skipped: their SSD is
// +∞. Returns the best position, or -1 when no window is valid.
int ScanSsd(const ImageF& frame_image, const FrameSegment& seg, const float kv[5],
            float err[kMaxPositions]) {
  const Sampler frame_at(frame_image);
  float fv[kMaxPositions + 4];
  const float u0 = seg.uf + seg.s_begin * seg.lx, v0 = seg.vf + seg.s_begin * seg.ly;
  for (int i = 0; i < seg.n_pos + 4; ++i)
    fv[i] = frame_at(u0 + (i - 2) * seg.lx, v0 + (i - 2) * seg.ly);
  int best = -1;
  float e_best = kInf;
  for (int j = 0; j < seg.n_pos; ++j) {
    float e = 0;
    for (int k = 0; k < 5; ++k) {
      const float r = fv[j + k] - kv[k];
      e += r * r;
    }
    if (!(e < kInf)) e = kInf;  // NaN
    err[j] = e;
    if (e < e_best) {
      e_best = e;
      best = j;
    }
  }
  return best;
}

// The smallest valid SSD not adjacent to the best; false when there is none.
bool SecondBest(const float err[kMaxPositions], int n_pos, int best, float* second) {
  *second = kInf;
  bool exists = false;
  for (int j = 0; j < n_pos; ++j) {
    if (std::abs(j - best) > 1 && err[j] < kInf) {
      *second = std::min(*second, err[j]);
      exists = true;
    }
  }
  return exists;
}

// Parabola through the best SSD and its neighbours: the sub-pixel offset of the minimum and its
// SSD. False (offset 0, the best's SSD) when a neighbour is missing.
bool RefineSubpixel(const float err[kMaxPositions], int n_pos, int best, float* offset,
                    float* e_min) {
  *offset = 0;
  *e_min = err[best];
  const bool subpixel =
      best > 0 && best < n_pos - 1 && err[best - 1] < kInf && err[best + 1] < kInf;
  if (subpixel) {
    const float em = err[best - 1], ep = err[best + 1];
    const float curv = em - 2 * err[best] + ep;
    if (curv > 1e-9f) {
      *offset = std::clamp(0.5f * (em - ep) / curv, -0.5f, 0.5f);
      *e_min = std::max(0.0f, err[best] - 0.25f * (em - ep) * *offset);
    }
  }
  return subpixel;
}

// Inverse depth of frame pixel (qu, qv) on the line, from the better conditioned coordinate.
float InverseDepthAt(const Eigen::Vector3f& A, const Eigen::Vector3f& b, const FrameSegment& seg,
                     float qu, float qv) {
  if (std::abs(seg.lx) >= std::abs(seg.ly)) return (A.x() - qu * A.z()) / (qu * b.z() - b.x());
  return (A.y() - qv * A.z()) / (qv * b.z() - b.y());
}

// The observation's inverse-depth variance, eq. 2.18: α² (geometric + photometric +
// discretisation), with α = δd/δλ (eq. 2.21) the inverse of the pixel speed along the line at d.
float ObservationVariance(const Eigen::Vector3f& A, const Eigen::Vector3f& b, float d,
                          const KeyframeLine& kl, float grad_line2, bool subpixel,
                          const StereoOptions& o) {
  const float iz = 1.0f / (A.z() + d * b.z());
  const float ju = (b.x() * A.z() - A.x() * b.z()) * iz * iz;
  const float jv = (b.y() * A.z() - A.y() * b.z()) * iz * iz;
  const float alpha2 = 1.0f / (ju * ju + jv * jv);
  const float cos2 = kl.g_line * kl.g_line / kl.g2;  // ⟨g, l⟩² of unit vectors
  const float var_geo = o.noise.sigma_line_px * o.noise.sigma_line_px / cos2;  // eq. 2.19
  const float var_photo =
      2.0f * o.noise.sigma_intensity * o.noise.sigma_intensity / (grad_line2 + 1e-6f);  // eq. 2.20
  const float var_disc = subpixel ? o.noise.var_subpixel_px2 : o.noise.var_no_subpixel_px2;
  return alpha2 * (var_geo + var_photo + var_disc);
}

}  // namespace

StereoStatus SearchEpipolar(const ImageF& kf_image, float gx, float gy, const ImageF& frame_image,
                            const StereoGeometry& geo, int x, int y, float d_min, float d_max,
                            float d_ref, const StereoOptions& o, StereoObservation* obs) {
  KeyframeLine kl;
  if (!MakeKeyframeLine(geo, x, y, gx, gy, o, &kl)) return StereoStatus::kNotUsable;
  const Eigen::Vector3f A = geo.KRKinv * Eigen::Vector3f(x, y, 1.0f);
  const Eigen::Vector3f& b = geo.Kt;
  if (!ClampInterval(A, b, &d_min, &d_max, &d_ref)) return StereoStatus::kNotUsable;

  float u_inf, v_inf, u_ref, v_ref;
  Project(A, b, 0.0f, &u_inf, &v_inf);
  Project(A, b, d_ref, &u_ref, &v_ref);
  // Epipolar-line length from infinity to the expected depth: the parallax this pair offers.
  if (std::sqrt((u_ref - u_inf) * (u_ref - u_inf) + (v_ref - v_inf) * (v_ref - v_inf)) <
      o.min_parallax_px) {
    return StereoStatus::kNotUsable;
  }
  FrameSegment seg;
  const StereoStatus seg_status = MakeFrameSegment(A, b, geo, d_min, d_max, o, &seg, obs);
  if (seg_status != StereoStatus::kOk) return seg_status;
  float sx, sy;
  if (!KeyframeStep(geo, A, b, d_ref, u_ref, v_ref, seg, o, &kl, &sx, &sy)) {
    return StereoStatus::kNotUsable;
  }
  float kv[5], grad_line2;
  const StereoStatus kf_status =
      SampleKeyframe(kf_image, geo.brightness, x, y, sx, sy, kv, &grad_line2);
  if (kf_status != StereoStatus::kOk) return kf_status;

  float err[kMaxPositions];
  const int best = ScanSsd(frame_image, seg, kv, err);
  if (best < 0) return StereoStatus::kOutOfImage;  // no valid sample window at all
  float second;
  // Uniqueness is untestable without a valid position apart from the best (as n_pos < 4 above).
  if (!SecondBest(err, seg.n_pos, best, &second)) return StereoStatus::kOutOfImage;
  float offset, e_min;
  const bool subpixel = RefineSubpixel(err, seg.n_pos, best, &offset, &e_min);
  if (e_min > o.max_ssd) return StereoStatus::kNoMatch;
  if (second < o.best_ratio * err[best]) return StereoStatus::kAmbiguous;

  const float s = seg.s_begin + best + offset;
  const float qu = seg.uf + s * seg.lx, qv = seg.vf + s * seg.ly;
  const float d = InverseDepthAt(A, b, seg, qu, qv);
  if (!std::isfinite(d) || !(d > 0) || !(A.z() + d * b.z() > 0)) return StereoStatus::kNoMatch;
  obs->idepth = d;
  obs->var = ObservationVariance(A, b, d, kl, grad_line2, subpixel, o);
  obs->ssd = e_min;
  obs->u = qu;
  obs->v = qv;
  return StereoStatus::kOk;
}

}  // namespace rsslam::depth

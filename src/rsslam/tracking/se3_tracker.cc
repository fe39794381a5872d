#include "rsslam/tracking/se3_tracker.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "rsslam/util/error.h"
#include "rsslam/util/timer.h"

namespace rsslam {

const char* ToString(TrackingLoss loss) {
  switch (loss) {
    case TrackingLoss::kNone:
      return "none";
    case TrackingLoss::kDiverged:
      return "diverged";
    case TrackingLoss::kTooFewGood:
      return "too few good residuals";
    case TrackingLoss::kLowGoodFraction:
      return "good fraction too small";
    case TrackingLoss::kHighCost:
      return "final cost too high";
    case TrackingLoss::kBadBrightness:
      return "brightness gain out of range";
    case TrackingLoss::kUnexplained:
      return "residual as large as the texture contrast";
  }
  return "?";
}

void SE3Tracker::Options::Check() const {
  auto fail = [](const std::string& what) { throw InputError("", 0, "SE3 tracker: " + what); };
  if (finest_level < 0 || coarsest_level < finest_level || coarsest_level >= kMaxTrackingLevels) {
    fail("need 0 <= finest_level <= coarsest_level < " + std::to_string(kMaxTrackingLevels));
  }
  for (int l = finest_level; l <= coarsest_level; ++l) {
    if (max_iterations[l] < 0) fail("max_iterations must be >= 0");
    if (!(convergence_eps[l] > 0 && convergence_eps[l] <= 1)) fail("convergence_eps in (0, 1]");
  }
  if (!(step_size_min_sq >= 0)) fail("step_size_min_sq must be >= 0");
  if (!(lambda_initial >= 0) || !(lambda_restart > 0))
    fail("lambda_initial >= 0, lambda_restart > 0");
  if (!(lambda_success_factor > 0 && lambda_success_factor <= 1))
    fail("lambda_success_factor in (0, 1]");
  if (!(lambda_fail_factor > 1)) fail("lambda_fail_factor must be > 1");
  if (!(two_sigma_i_sq > 0)) fail("two_sigma_i_sq must be > 0");
  if (!(var_weight >= 0)) fail("var_weight must be >= 0");
  if (!(huber_k > 0)) fail("huber_k must be > 0");
  if (!(max_diff_constant >= 0) || !(max_diff_grad_mult >= 0)) fail("max_diff_* must be >= 0");
  if (!(min_in_image_per_pixel >= 0) || min_in_image_absolute < 8) {
    fail("min_in_image_per_pixel >= 0 and min_in_image_absolute >= 8");
  }
  if (!(min_good_per_pixel >= 0) || !(min_good_fraction >= 0 && min_good_fraction <= 1)) {
    fail("min_good_per_pixel >= 0 and min_good_fraction in [0, 1]");
  }
  if (!(max_final_cost > 0)) fail("max_final_cost must be > 0");
  if (!(max_residual_to_contrast > 0)) fail("max_residual_to_contrast must be > 0");
  if (!(min_affine_gain > 0 && max_affine_gain > min_affine_gain)) {
    fail("need 0 < min_affine_gain < max_affine_gain");
  }
}

void ClassifyTrackingLoss(const SE3Tracker::Options& o, int finest_width, int finest_height,
                          SE3TrackingResult* result) {
  if (result->good < o.min_good_per_pixel * finest_width * finest_height) {
    result->lost = true;
    result->loss = TrackingLoss::kTooFewGood;
  } else if (result->good_fraction < o.min_good_fraction) {
    result->lost = true;
    result->loss = TrackingLoss::kLowGoodFraction;
  } else if (o.estimate_affine &&
             !(result->affine.a >= o.min_affine_gain && result->affine.a <= o.max_affine_gain)) {
    result->lost = true;
    result->loss = TrackingLoss::kBadBrightness;
  } else if (!(result->final_cost <= o.max_final_cost)) {
    result->lost = true;
    result->loss = TrackingLoss::kHighCost;
  } else if (!(result->residual_to_contrast <= o.max_residual_to_contrast)) {
    result->lost = true;
    result->loss = TrackingLoss::kUnexplained;
  } else {
    result->lost = false;
    result->loss = TrackingLoss::kNone;
  }
}

SE3Tracker::SE3Tracker() : SE3Tracker(Options()) {}
SE3Tracker::SE3Tracker(const Options& options) : options_(options) { options_.Check(); }

void SE3Tracker::SetMaxFinalCost(double max_final_cost) {
  if (!(max_final_cost > 0)) throw InputError("", 0, "max_final_cost must be > 0");
  options_.max_final_cost = max_final_cost;
}

namespace {

using V8 = Eigen::Array<float, kTrackingLanes, 1>;
using MapV8 = Eigen::Map<const V8>;

// Weights (eq. 2.16 + Huber) and normal equations over the compacted residual buffers, 8 lanes
// at a time in float; partial sums are flushed to double every kFlushBlocks blocks so the
// accumulated float error stays far below the noise of the data.
struct AccumulatorInputs {
  const float *xn, *yn, *iz, *res, *gx, *gy, *idepth, *var, *ikf, *mask;
  int n_padded;
  float tx, ty, tz, two_sigma_i_sq, var_weight, huber_k;
};

template <int N>
struct Accumulator {
  static constexpr int kNumH = N * (N + 1) / 2;
  static constexpr int kFlushBlocks = 64;

  __attribute__((noinline)) static void Run(const AccumulatorInputs& in,
                                            Eigen::Matrix<double, 8, 8>* H,
                                            Eigen::Matrix<double, 8, 1>* g, double* cost_sum) {
    double h_d[kNumH] = {}, g_d[N] = {}, cost_d = 0;
    V8 h[kNumH], gg[N], cost;
    auto clear = [&] {
      for (V8& x : h) x.setZero();
      for (V8& x : gg) x.setZero();
      cost.setZero();
    };
    auto flush = [&] {
      for (int k = 0; k < kNumH; ++k) h_d[k] += h[k].sum();
      for (int k = 0; k < N; ++k) g_d[k] += gg[k].sum();
      cost_d += cost.sum();
      clear();
    };
    clear();
    const float k = in.huber_k;
    int blocks = 0;
    for (int i = 0; i < in.n_padded; i += kTrackingLanes) {
      const V8 xn = MapV8(in.xn + i), yn = MapV8(in.yn + i), iz = MapV8(in.iz + i);
      const V8 r = MapV8(in.res + i), gx = MapV8(in.gx + i), gy = MapV8(in.gy + i);
      // ∂r/∂D (sign dropped, it is squared): G · ∂pixel/∂D, see DPixelDIdepth.
      const V8 drdd =
          (gx * (in.tx - in.tz * xn) + gy * (in.ty - in.tz * yn)) * iz / MapV8(in.idepth + i);
      const V8 inv_var = (in.two_sigma_i_sq + in.var_weight * MapV8(in.var + i) * drdd.square())
                             .inverse();      // eq. 2.16
      const V8 e = r.abs() * inv_var.sqrt();  // normalised residual, eq. 2.15
      const auto inlier = e < k;
      const V8 w = inlier.select(V8::Ones(), k / e.max(1e-20f)) * inv_var * MapV8(in.mask + i);
      cost += MapV8(in.mask + i) * inlier.select(0.5f * e.square(), k * (e - 0.5f * k));
      // J' = −∂r/∂θ: image derivative w.r.t. the pose (GradientTimesDPixelDPose), −I_kf, −1.
      V8 j[N];
      j[0] = iz * gx;
      j[1] = iz * gy;
      j[2] = -(gx * xn + gy * yn) * iz;
      j[3] = -gx * xn * yn - gy * (1.0f + yn.square());
      j[4] = gx * (1.0f + xn.square()) + gy * xn * yn;
      j[5] = gy * xn - gx * yn;
      if constexpr (N == 8) {
        j[6] = -MapV8(in.ikf + i);
        j[7] = -V8::Ones();
      }
      const V8 wr = w * r;
      int m = 0;
      for (int p = 0; p < N; ++p) {
        const V8 wj = w * j[p];
        gg[p] += j[p] * wr;
        for (int q = p; q < N; ++q) h[m++] += wj * j[q];
      }
      if (++blocks == kFlushBlocks) {
        flush();
        blocks = 0;
      }
    }
    flush();
    H->setZero();
    g->setZero();
    int m = 0;
    for (int p = 0; p < N; ++p) {
      (*g)(p) = -g_d[p];  // g = Σ w J r = −Σ w J' r
      for (int q = p; q < N; ++q) {
        (*H)(p, q) = h_d[m];
        (*H)(q, p) = h_d[m];
        ++m;
      }
    }
    *cost_sum = cost_d;
  }
};

bool Finite(const SE3& T) {
  return T.translation().allFinite() && T.so3().quaternion().coeffs().allFinite();
}

}  // namespace

SE3Tracker::NormalEquations SE3Tracker::Evaluate(const TrackingReferenceLevel& ref,
                                                 const TrackingFrameLevel& frame, const SE3& T_f_kf,
                                                 const AffineBrightness& affine) {
  RSSLAM_CHECK(!frame.empty());
  const int n = ref.num_points;
  const int n_padded = PadToLanes(n);
  const size_t cap = n_padded + kTrackingLanes;
  for (AlignedFloats* b : {&xn_, &yn_, &iz_, &res_, &gx_, &gy_, &idepth_, &var_, &ikf_, &mask_,
                           &u_all_, &v_all_, &xn_all_, &yn_all_, &iz_all_}) {
    if (b->size() < cap) b->resize(cap);
  }
  if (offset_all_.size() < cap) offset_all_.resize(cap);

  const Eigen::Matrix3f R = T_f_kf.rotationMatrix().cast<float>();
  const Eigen::Vector3f t = T_f_kf.translation().cast<float>();
  const float fx = static_cast<float>(frame.camera.fx), fy = static_cast<float>(frame.camera.fy);
  const float cx = static_cast<float>(frame.camera.cx), cy = static_cast<float>(frame.camera.cy);
  const float u_max = frame.width - 2.0f, v_max = frame.height - 2.0f;

  // Pass 1a (vectorised): warp and project every point; points outside the frame (or behind
  // the camera) get offset −1.
  {
    using V8i = Eigen::Array<int, kTrackingLanes, 1>;
    const float *X = ref.x.data(), *Y = ref.y.data(), *Z = ref.z.data();
    for (int i = 0; i < n_padded; i += kTrackingLanes) {
      const V8 x = MapV8(X + i), y = MapV8(Y + i), z = MapV8(Z + i);
      const V8 qx = R(0, 0) * x + R(0, 1) * y + R(0, 2) * z + t.x();
      const V8 qy = R(1, 0) * x + R(1, 1) * y + R(1, 2) * z + t.y();
      const V8 qz = R(2, 0) * x + R(2, 1) * y + R(2, 2) * z + t.z();
      const V8 iz = qz.max(1e-6f).inverse();
      const V8 xn = qx * iz, yn = qy * iz;
      const V8 u = fx * xn + cx, v = fy * yn + cy;
      const auto inside = (qz > 1e-6f) && (u > 1.0f) && (v > 1.0f) && (u < u_max) && (v < v_max);
      Eigen::Map<V8>(u_all_.data() + i) = u;
      Eigen::Map<V8>(v_all_.data() + i) = v;
      Eigen::Map<V8>(xn_all_.data() + i) = xn;
      Eigen::Map<V8>(yn_all_.data() + i) = yn;
      Eigen::Map<V8>(iz_all_.data() + i) = iz;
      // u, v are clamped before the conversion so every lane converts safely.
      const V8i off =
          v.max(0.0f).min(v_max).cast<int>() * frame.width + u.max(0.0f).min(u_max).cast<int>();
      Eigen::Map<V8i>(offset_all_.data() + i) = inside.select(off, V8i::Constant(-1));
    }
  }

  // Pass 1b: bilinear samples of (I, gx, gy) and compaction. The frame pyramid is larger than
  // the caches, so the corner rows of a point a few iterations ahead are prefetched.
  const float a = static_cast<float>(affine.a), b = static_cast<float>(affine.b);
  const float diff_c = static_cast<float>(options_.max_diff_constant);
  const float diff_g = static_cast<float>(options_.max_diff_grad_mult);
  const float* igg = frame.igg.data();
  const size_t row4 = 4 * static_cast<size_t>(frame.width);
  float *o_xn = xn_.data(), *o_yn = yn_.data(), *o_iz = iz_.data(), *o_r = res_.data();
  float *o_gx = gx_.data(), *o_gy = gy_.data(), *o_d = idepth_.data(), *o_v = var_.data();
  float* o_i = ikf_.data();
  const int* offsets = offset_all_.data();
  constexpr int kPrefetchAhead = 32;
  int m = 0, good = 0;
  double r2_sum = 0, i_sum = 0, i2_sum = 0;  // for the residual-to-contrast ratio
  for (int i = 0; i < n; ++i) {
    if (i + kPrefetchAhead < n && offsets[i + kPrefetchAhead] >= 0) {
      const float* pf = igg + 4 * static_cast<size_t>(offsets[i + kPrefetchAhead]);
      __builtin_prefetch(pf);
      __builtin_prefetch(pf + row4);
    }
    const int off = offsets[i];
    if (off < 0) continue;
    const float u = u_all_[i], v = v_all_[i];
    const float wx = u - static_cast<float>(static_cast<int>(u));
    const float wy = v - static_cast<float>(static_cast<int>(v));
    using A4 = Eigen::Array4f;
    const float* p0 = igg + 4 * static_cast<size_t>(off);
    const float* p1 = p0 + row4;
    const A4 s =
        (1.0f - wy) * ((1.0f - wx) * Eigen::Map<const A4>(p0) + wx * Eigen::Map<const A4>(p0 + 4)) +
        wy * ((1.0f - wx) * Eigen::Map<const A4>(p1) + wx * Eigen::Map<const A4>(p1 + 4));
    if (!std::isfinite(s[0])) continue;  // no scene there (a rectified frame's border fill)
    const float intensity = ref.intensity[i];
    const float r = a * intensity + b - s[0];  // eq. 2.17
    good += (r * r < diff_c + diff_g * (s[1] * s[1] + s[2] * s[2])) ? 1 : 0;
    r2_sum += r * r;
    i_sum += intensity;
    i2_sum += static_cast<double>(intensity) * intensity;
    o_xn[m] = xn_all_[i];
    o_yn[m] = yn_all_[i];
    o_iz[m] = iz_all_[i];
    o_r[m] = r;
    o_gx[m] = fx * s[1];
    o_gy[m] = fy * s[2];
    o_d[m] = ref.idepth[i];
    o_v[m] = ref.idepth_var[i];
    o_i[m] = intensity;
    ++m;
  }
  NormalEquations ne;
  ne.dim = options_.estimate_affine ? 8 : 6;
  ne.num_residuals = m;
  ne.good = good;
  ne.bad = m - good;
  if (m > 1) {
    const double mean_i = i_sum / m;
    const double contrast_var = std::max(0.0, i2_sum / m - mean_i * mean_i) * affine.a * affine.a;
    ne.residual_to_contrast = contrast_var > 0 ? (r2_sum / m) / (2.0 * contrast_var)
                                               : std::numeric_limits<double>::infinity();
  }
  const int m_padded = PadToLanes(m);
  float* mask = mask_.data();
  for (int i = 0; i < m; i += kTrackingLanes) Eigen::Map<V8>(mask + i).setOnes();
  for (int i = m; i < m_padded; ++i) {
    o_xn[i] = o_yn[i] = o_r[i] = o_gx[i] = o_gy[i] = o_v[i] = o_i[i] = 0.0f;
    o_iz[i] = o_d[i] = 1.0f;
    mask[i] = 0.0f;
  }

  // Pass 2: weights and normal equations (vectorised).
  const AccumulatorInputs in{o_xn,
                             o_yn,
                             o_iz,
                             o_r,
                             o_gx,
                             o_gy,
                             o_d,
                             o_v,
                             o_i,
                             mask,
                             m_padded,
                             t.x(),
                             t.y(),
                             t.z(),
                             static_cast<float>(options_.two_sigma_i_sq),
                             static_cast<float>(options_.var_weight),
                             static_cast<float>(options_.huber_k)};
  if (options_.estimate_affine) {
    Accumulator<8>::Run(in, &ne.H, &ne.g, &ne.cost_sum);
  } else {
    Accumulator<6>::Run(in, &ne.H, &ne.g, &ne.cost_sum);
  }
  return ne;
}

SE3TrackingResult SE3Tracker::Track(const TrackingReference& reference, const TrackingFrame& frame,
                                    const SE3& T_kf_f_guess, const AffineBrightness& affine_guess) {
  const Options& o = options_;
  if (reference.num_levels() <= o.coarsest_level || frame.num_levels() <= o.coarsest_level) {
    throw InputError("", 0, "SE3 tracker: the pyramids have fewer levels than coarsest_level + 1");
  }
  if (frame.level(0).width != reference.camera().width ||
      frame.level(0).height != reference.camera().height) {
    throw InputError("", 0, "SE3 tracker: frame and keyframe differ in size");
  }
  for (int l = o.finest_level; l <= o.coarsest_level; ++l) {
    if (frame.level(l).empty()) {
      throw InputError("", 0, "SE3 tracker: frame pyramid lacks level " + std::to_string(l));
    }
  }

  SE3TrackingResult result;
  SE3 T_f_kf = T_kf_f_guess.Inverse();
  AffineBrightness ab = affine_guess;
  const int dim = o.estimate_affine ? 8 : 6;
  auto finish_lost = [&](TrackingLoss why) {
    result.T_kf_f = Finite(T_f_kf) ? T_f_kf.Inverse() : T_kf_f_guess;
    result.affine = ab;
    result.lost = true;
    result.loss = why;
    result.final_cost = std::numeric_limits<double>::infinity();
    return result;
  };
  auto too_few = [&](const NormalEquations& ne, int lvl) {
    const TrackingFrameLevel& fl = frame.level(lvl);
    const double need =
        std::max<double>(o.min_in_image_absolute, o.min_in_image_per_pixel * fl.width * fl.height);
    return ne.num_residuals < need || !std::isfinite(ne.cost_sum);
  };

  NormalEquations ne;
  for (int lvl = o.coarsest_level; lvl >= o.finest_level; --lvl) {
    const TrackingReferenceLevel& rl = reference.level(lvl);
    const TrackingFrameLevel& fl = frame.level(lvl);
    const Stopwatch level_time;
    SE3TrackingLevelStats st;
    st.level = lvl;
    ne = Evaluate(rl, fl, T_f_kf, ab);
    ++st.evaluations;
    if (too_few(ne, lvl)) {
      result.levels.push_back(st);
      return finish_lost(TrackingLoss::kDiverged);
    }
    double last_cost = ne.cost_sum / ne.num_residuals;
    st.initial_cost = last_cost;
    double lambda = o.lambda_initial;
    bool converged = false;
    for (int it = 0; it < o.max_iterations[lvl] && !converged; ++it) {
      for (int tries = 1;; ++tries) {
        Eigen::MatrixXd A = ne.H.topLeftCorner(dim, dim);
        const double tiny = 1e-12 * std::max(A.diagonal().maxCoeff(), 1e-30);
        for (int d = 0; d < dim; ++d) A(d, d) = A(d, d) * (1.0 + lambda) + tiny;
        const Eigen::VectorXd delta = A.ldlt().solve(-ne.g.head(dim));
        ++st.iterations;
        if (!delta.allFinite()) {
          result.levels.push_back(st);
          return finish_lost(TrackingLoss::kDiverged);
        }
        const SE3 T_new = SE3::Exp(delta.head<6>()) * T_f_kf;
        AffineBrightness ab_new = ab;
        if (dim == 8) {
          ab_new.a += delta(6);
          ab_new.b += delta(7);
        }
        NormalEquations ne_new = Evaluate(rl, fl, T_new, ab_new);
        ++st.evaluations;
        const double cost_new =
            too_few(ne_new, lvl) ? INFINITY : ne_new.cost_sum / ne_new.num_residuals;
        if (cost_new < last_cost) {
          T_f_kf = T_new;
          ab = ab_new;
          ne = std::move(ne_new);
          converged = cost_new / last_cost > o.convergence_eps[lvl];
          last_cost = cost_new;
          lambda = lambda <= o.lambda_restart ? 0.0 : lambda * o.lambda_success_factor;
          break;
        }
        if (!(delta.squaredNorm() > o.step_size_min_sq) || tries >= 30) {
          converged = true;
          break;
        }
        lambda = lambda == 0.0 ? o.lambda_restart : lambda * std::pow(o.lambda_fail_factor, tries);
      }
    }
    st.final_cost = last_cost;
    st.num_residuals = ne.num_residuals;
    st.good = ne.good;
    st.bad = ne.bad;
    st.time_s = level_time.ElapsedSeconds();
    result.levels.push_back(st);
  }

  if (!Finite(T_f_kf)) return finish_lost(TrackingLoss::kDiverged);
  const TrackingFrameLevel& fine = frame.level(o.finest_level);
  result.T_kf_f = T_f_kf.Inverse();
  result.affine = ab;
  result.good = ne.good;
  result.bad = ne.bad;
  result.good_fraction = ne.num_residuals > 0 ? double(ne.good) / ne.num_residuals : 0.0;
  const int ref_points = reference.level(o.finest_level).num_points;
  result.point_usage = ref_points > 0 ? double(ne.num_residuals) / ref_points : 0.0;
  result.final_cost = result.levels.back().final_cost;
  result.residual_to_contrast = ne.residual_to_contrast;
  result.hessian = ne.H.topLeftCorner<6, 6>();
  ClassifyTrackingLoss(o, fine.width, fine.height, &result);
  return result;
}

}  // namespace rsslam

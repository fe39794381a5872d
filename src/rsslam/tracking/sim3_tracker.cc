#include "rsslam/tracking/sim3_tracker.h"

#include <Eigen/Cholesky>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
// The 8-lane kernel is compiled for AVX2 + FMA and picked at run time (as SE3Tracker's), so the
// build needs no extra flags and the binary still runs on any x86-64.
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define RSSLAM_SIM3_AVX2 1
#include <immintrin.h>
#else
#define RSSLAM_SIM3_AVX2 0
#endif
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

#include "rsslam/util/error.h"

namespace rsslam {

void Sim3Tracker::Options::Check() const {
  auto fail = [](const std::string& what) { throw InputError("", 0, "Sim3 tracker: " + what); };
  if (finest_level < 0 || coarsest_level < finest_level || coarsest_level >= kMaxTrackingLevels) {
    fail("need 0 <= finest_level <= coarsest_level < " + std::to_string(kMaxTrackingLevels));
  }
  for (int l = finest_level; l <= coarsest_level; ++l) {
    if (max_iterations[l] < 0) fail("max_iterations must be >= 0");
    if (!(convergence_eps[l] > 0 && convergence_eps[l] <= 1)) fail("convergence_eps in (0, 1]");
  }
  if (!(step_size_min_sq >= 0) || !(lambda_restart > 0) ||
      !(lambda_success_factor > 0 && lambda_success_factor <= 1) || !(lambda_fail_factor > 1)) {
    fail("invalid Levenberg–Marquardt parameters");
  }
  if (!(two_sigma_i_sq > 0) || !(var_weight >= 0) || !(huber_k > 0)) {
    fail("two_sigma_i_sq > 0, var_weight >= 0 and huber_k > 0 required");
  }
  if (min_depth_residuals < 8 || min_photometric_residuals < 8) fail("minimum counts must be >= 8");
  if (!(min_good_fraction >= 0 && min_good_fraction <= 1) || !(max_final_cost > 0)) {
    fail("min_good_fraction in [0, 1], max_final_cost > 0");
  }
}

Sim3Tracker::Sim3Tracker() : Sim3Tracker(Options()) {}
Sim3Tracker::Sim3Tracker(const Options& options) : options_(options) { options_.Check(); }

namespace {

// Everything one evaluation of a level reads, in float.
struct Sim3KernelInputs {
  const float *x, *y, *z, *var, *intensity;  // reference SoA (z = 1/D), padded to lanes
  int n;                                     // reference points
  const float* igg;                          // current image (I, gx, gy, 0) per pixel
  const float* depth;                        // current depth (D or NaN, V) per pixel
  int width;
  float sR[3][3], t[3];  // S_cur_ref
  float fx, fy, cx, cy, u_max, v_max;
  float a, b;  // fixed affine brightness
  float two_sigma_i_sq, var_weight, huber_k, diff_c, diff_g;
};

// Double sums of one evaluation; h is the upper triangle of H, row-major.
struct Sim3KernelSums {
  double h[28] = {}, g[7] = {};
  double cost = 0;
  int photometric = 0, depth = 0, good = 0;
};

namespace baseline {
#define RSSLAM_SIM3_LANES 4
#include "rsslam/tracking/sim3_kernel.inc"
#undef RSSLAM_SIM3_LANES
}  // namespace baseline

#if RSSLAM_SIM3_AVX2
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2,fma"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2,fma")
#endif
namespace avx2 {
#define RSSLAM_SIM3_LANES 8
#include "rsslam/tracking/sim3_kernel.inc"
#undef RSSLAM_SIM3_LANES
}  // namespace avx2
#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif
#endif  // RSSLAM_SIM3_AVX2

}  // namespace

// (D, V) per pixel of a depth level for the kernel's bilinear cells: D is NaN where the pixel
// holds no estimate the trackers can use (UsableIdepth).
AlignedFloats Sim3Tracker::DepthSamples(const DepthMap& depth) {
  AlignedFloats out(2 * depth.size());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (size_t i = 0; i < depth.size(); ++i) {
    const bool usable = UsableIdepth(depth, static_cast<int>(i));
    out[2 * i] = usable ? depth.idepth[i] : nan;
    out[2 * i + 1] = usable ? depth.idepth_var[i] : 0.0f;
  }
  return out;
}

Sim3Tracker::NormalEquations Sim3Tracker::Evaluate(const TrackingReferenceLevel& ref,
                                                   const TrackingFrameLevel& cur,
                                                   const DepthMap& cur_depth,
                                                   const Sim3& S_cur_ref) const {
  RSSLAM_CHECK(cur_depth.width == cur.width && cur_depth.height == cur.height);
  return Evaluate(ref, cur, DepthSamples(cur_depth), S_cur_ref);
}

Sim3Tracker::NormalEquations Sim3Tracker::Evaluate(const TrackingReferenceLevel& ref,
                                                   const TrackingFrameLevel& cur,
                                                   const AlignedFloats& depth_samples,
                                                   const Sim3& S_cur_ref) const {
  const Options& o = options_;
  RSSLAM_CHECK(!cur.empty());
  RSSLAM_CHECK(depth_samples.size() == 2 * static_cast<size_t>(cur.width) * cur.height);
  Sim3KernelInputs in;
  in.x = ref.x.data();
  in.y = ref.y.data();
  in.z = ref.z.data();
  in.var = ref.idepth_var.data();
  in.intensity = ref.intensity.data();
  in.n = ref.num_points;
  in.igg = cur.igg.data();
  in.depth = depth_samples.data();
  in.width = cur.width;
  const Mat3 sR = S_cur_ref.scale() * S_cur_ref.rotationMatrix();
  const Vec3 t = S_cur_ref.translation();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) in.sR[r][c] = static_cast<float>(sR(r, c));
    in.t[r] = static_cast<float>(t(r));
  }
  in.fx = static_cast<float>(cur.camera.fx);
  in.fy = static_cast<float>(cur.camera.fy);
  in.cx = static_cast<float>(cur.camera.cx);
  in.cy = static_cast<float>(cur.camera.cy);
  in.u_max = cur.width - 2.0f;
  in.v_max = cur.height - 2.0f;
  in.a = static_cast<float>(o.affine.a);
  in.b = static_cast<float>(o.affine.b);
  in.two_sigma_i_sq = static_cast<float>(o.two_sigma_i_sq);
  in.var_weight = static_cast<float>(o.var_weight);
  in.huber_k = static_cast<float>(o.huber_k);
  in.diff_c = static_cast<float>(o.max_diff_constant);
  in.diff_g = static_cast<float>(o.max_diff_grad_mult);

  Sim3KernelSums s;
#if RSSLAM_SIM3_AVX2
  if (o.allow_avx2 && SE3Tracker::Avx2KernelAvailable()) {
    avx2::RunSim3Kernel(in, &s);
  } else {
    baseline::RunSim3Kernel(in, &s);
  }
#else
  baseline::RunSim3Kernel(in, &s);
#endif
  NormalEquations ne;
  int m = 0;
  for (int p = 0; p < 7; ++p) {
    ne.g(p) = s.g[p];
    for (int q = p; q < 7; ++q) {
      ne.H(p, q) = ne.H(q, p) = s.h[m];
      ++m;
    }
  }
  ne.cost_sum = s.cost;
  ne.photometric = s.photometric;
  ne.depth = s.depth;
  ne.good = s.good;
  return ne;
}

Sim3TrackingResult Sim3Tracker::Track(const TrackingReference& reference,
                                      const TrackingFrame& current_image,
                                      const DepthPyramid& current_depth,
                                      const Sim3& S_ref_cur_guess) const {
  const Options& o = options_;
  const int need = o.coarsest_level + 1;
  if (reference.num_levels() < need || current_image.num_levels() < need ||
      static_cast<int>(current_depth.levels.size()) < need) {
    throw InputError("", 0, "Sim3 tracker: the pyramids have fewer levels than coarsest_level + 1");
  }
  for (int l = o.finest_level; l <= o.coarsest_level; ++l) {
    if (current_image.level(l).empty() ||
        current_depth.levels[l].width != current_image.level(l).width ||
        current_depth.levels[l].height != current_image.level(l).height ||
        current_image.level(l).width != reference.level(l).camera.width ||
        current_image.level(l).height != reference.level(l).camera.height) {
      throw InputError("", 0, "Sim3 tracker: pyramid sizes disagree at level " + std::to_string(l));
    }
  }

  Sim3TrackingResult result;
  Sim3 S_cur_ref = S_ref_cur_guess.Inverse();
  auto lost = [&](TrackingLoss why) {
    result.S_ref_cur = S_cur_ref.translation().allFinite() && std::isfinite(S_cur_ref.scale())
                           ? S_cur_ref.Inverse()
                           : S_ref_cur_guess;
    result.lost = true;
    result.loss = why;
    result.final_cost = std::numeric_limits<double>::infinity();
    return result;
  };
  auto too_few = [&](const NormalEquations& ne) {
    return ne.photometric < o.min_photometric_residuals || ne.depth < o.min_depth_residuals ||
           !std::isfinite(ne.cost_sum);
  };
  auto mean_cost = [](const NormalEquations& ne) {
    return ne.cost_sum / std::max(1, ne.photometric + ne.depth);
  };

  NormalEquations ne;
  for (int lvl = o.coarsest_level; lvl >= o.finest_level; --lvl) {
    const TrackingReferenceLevel& rl = reference.level(lvl);
    const TrackingFrameLevel& cl = current_image.level(lvl);
    const AlignedFloats dl = DepthSamples(current_depth.levels[lvl]);
    Sim3TrackingLevelStats st;
    st.level = lvl;
    ne = Evaluate(rl, cl, dl, S_cur_ref);
    if (too_few(ne)) {
      result.levels.push_back(st);
      return lost(TrackingLoss::kDiverged);
    }
    double last_cost = mean_cost(ne);
    st.initial_cost = last_cost;
    double lambda = 0.0;
    bool converged = false;
    for (int it = 0; it < o.max_iterations[lvl] && !converged; ++it) {
      for (int tries = 1;; ++tries) {
        Mat7 A = ne.H;
        const double tiny = 1e-12 * std::max(A.diagonal().maxCoeff(), 1e-30);
        for (int d = 0; d < 7; ++d) A(d, d) = A(d, d) * (1.0 + lambda) + tiny;
        const Vec7 delta = A.ldlt().solve(-ne.g);
        ++st.iterations;
        if (!delta.allFinite()) {
          result.levels.push_back(st);
          return lost(TrackingLoss::kDiverged);
        }
        const Sim3 S_new = Sim3::Exp(delta) * S_cur_ref;
        NormalEquations ne_new = Evaluate(rl, cl, dl, S_new);
        const double cost_new = too_few(ne_new) ? INFINITY : mean_cost(ne_new);
        if (cost_new < last_cost) {
          S_cur_ref = S_new;
          ne = ne_new;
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
    st.photometric_residuals = ne.photometric;
    st.depth_residuals = ne.depth;
    result.levels.push_back(st);
  }

  result.S_ref_cur = S_cur_ref.Inverse();
  // H is for S_cur_ref' = Exp(δ) S_cur_ref. With S_ref_cur' = Exp(ε) S_ref_cur,
  // S_cur_ref' = S_cur_ref Exp(−ε) = Exp(−Ad(S_cur_ref) ε) S_cur_ref, so δ = −Ad ε and the
  // quadratic form δᵀ H δ becomes εᵀ (Adᵀ H Ad) ε.
  const Mat7 Ad = S_cur_ref.Adjoint();
  result.information = Ad.transpose() * ne.H * Ad;
  result.photometric_residuals = ne.photometric;
  result.depth_residuals = ne.depth;
  result.good_fraction = ne.photometric > 0 ? double(ne.good) / ne.photometric : 0.0;
  result.final_cost = result.levels.back().final_cost;
  if (result.good_fraction < o.min_good_fraction) {
    result.loss = TrackingLoss::kLowGoodFraction;
  } else if (!(result.final_cost <= o.max_final_cost)) {
    result.loss = TrackingLoss::kHighCost;
  } else {
    result.loss = TrackingLoss::kNone;
  }
  result.lost = result.loss != TrackingLoss::kNone;
  return result;
}

}  // namespace rsslam

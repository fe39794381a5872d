#include "rsslam/tracking/sim3_tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Cholesky>

#include "rsslam/tracking/photometric_model.h"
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

// Bilinear inverse depth of the current keyframe with the derivative of the interpolant; only
// where all four neighbours carry an estimate.
bool SampleDepth(const DepthMap& dm, double u, double v, Sample3* s, double* var) {
  const int ix = static_cast<int>(u), iy = static_cast<int>(v);
  if (ix < 0 || iy < 0 || ix + 1 >= dm.width || iy + 1 >= dm.height) return false;
  const int i00 = dm.index(ix, iy), i01 = i00 + 1, i10 = i00 + dm.width, i11 = i10 + 1;
  if (!UsableIdepth(dm, i00) || !UsableIdepth(dm, i01) || !UsableIdepth(dm, i10) ||
      !UsableIdepth(dm, i11)) {
    return false;
  }
  const double fx = u - ix, fy = v - iy;
  const double d00 = dm.idepth[i00], d01 = dm.idepth[i01], d10 = dm.idepth[i10],
               d11 = dm.idepth[i11];
  s->value = (1 - fy) * ((1 - fx) * d00 + fx * d01) + fy * ((1 - fx) * d10 + fx * d11);
  s->d_u = (1 - fy) * (d01 - d00) + fy * (d11 - d10);
  s->d_v = (1 - fx) * (d10 - d00) + fx * (d11 - d01);
  *var = (1 - fy) * ((1 - fx) * dm.idepth_var[i00] + fx * dm.idepth_var[i01]) +
         fy * ((1 - fx) * dm.idepth_var[i10] + fx * dm.idepth_var[i11]);
  return true;
}

double Huber(double e, double k) { return e < k ? 0.5 * e * e : k * (e - 0.5 * k); }
double HuberWeight(double e, double k) { return e < k ? 1.0 : k / e; }

}  // namespace

Sim3Tracker::NormalEquations Sim3Tracker::Evaluate(const TrackingReferenceLevel& ref,
                                                   const TrackingFrameLevel& cur,
                                                   const DepthMap& cur_depth,
                                                   const Sim3& S_cur_ref) const {
  const Options& o = options_;
  NormalEquations ne;
  const Mat3 sR = S_cur_ref.scale() * S_cur_ref.rotationMatrix();
  const Vec3 t = S_cur_ref.translation();
  const PinholeCamera& cam = cur.camera;
  auto image_sampler = [&](double u, double v) {
    float s[3];
    cur.Sample(static_cast<float>(u), static_cast<float>(v), s);
    return Sample3{s[0], s[1], s[2]};
  };
  for (int i = 0; i < ref.num_points; ++i) {
    const Vec3 p(ref.x[i], ref.y[i], ref.z[i]);
    const Vec3 q = sR * p + t;
    if (!(q.z() > 1e-6)) continue;
    const ProjectedPoint pp = ProjectPoint(cam, q);
    if (!(pp.u > 1 && pp.v > 1 && pp.u < cur.width - 2 && pp.v < cur.height - 2)) continue;
    const PhotometricTerm ph =
        EvaluatePhotometric(cam, sR, t, p, ref.idepth[i], ref.idepth_var[i], ref.intensity[i],
                            o.affine.a, o.affine.b, o.two_sigma_i_sq, o.var_weight, image_sampler);
    {
      const Sample3 s = image_sampler(pp.u, pp.v);
      ne.good += ph.residual * ph.residual <
                         o.max_diff_constant + o.max_diff_grad_mult * (s.d_u * s.d_u + s.d_v * s.d_v)
                     ? 1
                     : 0;
      const double e = std::abs(ph.residual) / std::sqrt(ph.variance);
      const double w = HuberWeight(e, o.huber_k) / ph.variance;
      Vec7 J = Vec7::Zero();
      J.head<6>() = ph.jacobian.head<6>().transpose();  // no σ column (see photometric_model.h)
      ne.H.noalias() += w * J * J.transpose();
      ne.g.noalias() += w * ph.residual * J;
      ne.cost_sum += Huber(e, o.huber_k);
      ++ne.photometric;
    }
    Sample3 ds;
    double var_cur = 0;
    if (!SampleDepth(cur_depth, pp.u, pp.v, &ds, &var_cur)) continue;
    const DepthTerm dt =
        EvaluateDepth(cam, sR, t, p, ref.idepth[i], ref.idepth_var[i], var_cur, o.var_weight,
                      [&](double, double) { return ds; });
    const double e = std::abs(dt.residual) / std::sqrt(dt.variance);
    const double w = HuberWeight(e, o.huber_k) / dt.variance;
    const Vec7 J = dt.jacobian.transpose();
    ne.H.noalias() += w * J * J.transpose();
    ne.g.noalias() += w * dt.residual * J;
    ne.cost_sum += Huber(e, o.huber_k);
    ++ne.depth;
  }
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
    const DepthMap& dl = current_depth.levels[lvl];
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

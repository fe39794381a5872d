#include "rsslam/tracking/rs_se3_tracker.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "rsslam/util/error.h"
#include "rsslam/util/timer.h"

namespace rsslam {

void RsSE3Tracker::Options::Check() const {
  base.Check();
  if (!(velocity_prior_weight_v >= 0) || !(velocity_prior_weight_w >= 0)) {
    throw InputError("", 0, "RS tracker: velocity prior weights must be >= 0");
  }
  if (row_iterations < 1 || row_iterations > 20) {
    throw InputError("", 0, "RS tracker: row_iterations must be in [1, 20]");
  }
}

RsSE3Tracker::RsSE3Tracker() : RsSE3Tracker(Options()) {}
RsSE3Tracker::RsSE3Tracker(const Options& options) : options_(options), jac_(14) {
  options_.Check();
}

void RsSE3Tracker::SetMaxFinalCost(double max_final_cost) {
  if (!(max_final_cost > 0)) throw InputError("", 0, "max_final_cost must be > 0");
  options_.base.max_final_cost = max_final_cost;
}

namespace {

constexpr int kTableEntries = 257;
constexpr int kTableStride = 21;  // Exp(−τω) (9), Exp(−τω) τ v (3), J_l(−τω) (9)

using V8 = Eigen::Array<float, kTrackingLanes, 1>;
using MapV8 = Eigen::Map<const V8>;

struct AccumulatorInputs {
  const float* jac[14];
  const float *res, *drdd, *var, *mask;
  int n_padded;
  float two_sigma_i_sq, var_weight, huber_k;
};

// Weights (eq. 2.16 + Huber) and normal equations over the compacted buffers, 8 lanes at a time
// in float with periodic flushes to double (as SE3Tracker's accumulator).
template <int N>
__attribute__((noinline)) void Accumulate(const AccumulatorInputs& in,
                                          Eigen::Matrix<double, 14, 14>* H,
                                          Eigen::Matrix<double, 14, 1>* g, double* cost_sum) {
  constexpr int kNumH = N * (N + 1) / 2;
  constexpr int kFlushBlocks = 64;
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
    const V8 r = MapV8(in.res + i), drdd = MapV8(in.drdd + i), mask = MapV8(in.mask + i);
    const V8 inv_var =
        (in.two_sigma_i_sq + in.var_weight * MapV8(in.var + i) * drdd.square()).inverse();
    const V8 e = r.abs() * inv_var.sqrt();  // eq. 2.15
    // Huber without select() (lane-by-lane in Eigen 3.4): weight min(1, k/e) = k / max(e, k),
    // cost ½ min(e, k)² + k (e − min(e, k)).
    const V8 ek = e.min(k);
    const V8 w = (k / e.max(k)) * inv_var * mask;
    cost += mask * (0.5f * ek.square() + k * (e - ek));
    V8 j[N];
    for (int p = 0; p < N; ++p) j[p] = MapV8(in.jac[p] + i);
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
    (*g)(p) = -g_d[p];  // g = Σ w J r with J = −J' (J' = ∂I_f/∂θ as stored)
    for (int q = p; q < N; ++q) {
      (*H)(p, q) = h_d[m];
      (*H)(q, p) = h_d[m];
      ++m;
    }
  }
  *cost_sum = cost_d;
}

bool Finite(const SE3& T) {
  return T.translation().allFinite() && T.so3().quaternion().coeffs().allFinite();
}

}  // namespace

void RsSE3Tracker::BuildRowTable(const RowTimeModel& rows, const TrackingFrameLevel& frame,
                                 const Vec6& velocity) {
  // τ over the rows from half an image above to half an image below the frame: points that
  // iterate further are outside the image anyway (τ is clamped there).
  const double yn_a = (-0.5 * frame.height - frame.camera.cy) / frame.camera.fy;
  const double yn_b = (1.5 * frame.height - frame.camera.cy) / frame.camera.fy;
  const double tau_a = rows.Tau(yn_a), tau_b = rows.Tau(yn_b);
  table_tau0_ = std::min(tau_a, tau_b);
  const double span = std::max(tau_a, tau_b) - table_tau0_;
  table_size_ = span > 0 ? kTableEntries : 1;
  table_dtau_ = span > 0 ? span / (kTableEntries - 1) : 1.0;
  table_.resize(static_cast<size_t>(table_size_) * kTableStride);
  const Vec3 v = velocity.head<3>(), w = velocity.tail<3>();
  for (int k = 0; k < table_size_; ++k) {
    const double tau = table_tau0_ + k * table_dtau_;
    const Mat3 R = SO3::Exp(-tau * w).matrix();
    const Vec3 d = R * (tau * v);
    const Mat3 Jl = SO3LeftJacobian<double>(-tau * w);
    float* e = table_.data() + static_cast<size_t>(k) * kTableStride;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        e[3 * r + c] = static_cast<float>(R(r, c));
        e[12 + 3 * r + c] = static_cast<float>(Jl(r, c));
      }
      e[9 + r] = static_cast<float>(d(r));
    }
  }
}

RsSE3Tracker::NormalEquations RsSE3Tracker::Evaluate(const TrackingReferenceLevel& ref,
                                                     const TrackingFrameLevel& frame,
                                                     const RowTimeModel& rows, const SE3& T_f_kf,
                                                     const Vec6& velocity,
                                                     const AffineBrightness& affine) {
  RSSLAM_CHECK(!frame.empty());
  const SE3Tracker::Options& o = options_.base;
  BuildRowTable(rows, frame, velocity);
  const int n = ref.num_points;
  const size_t cap = PadToLanes(n) + kTrackingLanes;
  for (AlignedFloats& b : jac_) {
    if (b.size() < cap) b.resize(cap);
  }
  for (AlignedFloats* b : {&res_, &drdd_, &var_, &ikf_, &mask_}) {
    if (b->size() < cap) b->resize(cap);
  }

  const Eigen::Matrix3f R = T_f_kf.rotationMatrix().cast<float>();
  const Eigen::Vector3f t = T_f_kf.translation().cast<float>();
  const Eigen::Vector3f vel_v = velocity.head<3>().cast<float>();
  const Eigen::Vector3f vel_w = velocity.tail<3>().cast<float>();
  const float fx = static_cast<float>(frame.camera.fx), fy = static_cast<float>(frame.camera.fy);
  const float cx = static_cast<float>(frame.camera.cx), cy = static_cast<float>(frame.camera.cy);
  const float u_max = frame.width - 2.0f, v_max = frame.height - 2.0f;
  const float ra = static_cast<float>(rows.a), rb = static_cast<float>(rows.b);
  const float tau0 = static_cast<float>(table_tau0_);
  const float inv_dtau = static_cast<float>(1.0 / table_dtau_);
  const float s_max = static_cast<float>(table_size_ - 1) - 1e-3f;
  const float* table = table_.data();
  const int last_entry = table_size_ - 1;
  const float a_gain = static_cast<float>(affine.a), b_off = static_cast<float>(affine.b);
  const float diff_c = static_cast<float>(o.max_diff_constant);
  const float diff_g = static_cast<float>(o.max_diff_grad_mult);
  const int iterations = options_.row_iterations;
  const float* igg = frame.igg.data();
  const size_t row4 = 4 * static_cast<size_t>(frame.width);
  const bool with_affine = o.estimate_affine;
  float* jac[14];
  for (int k = 0; k < 14; ++k) jac[k] = jac_[k].data();

  // One table row interpolated at τ (12 values: Exp(−τω), Exp(−τω) τ v), optionally J_l too.
  float pose[21];
  auto interpolate = [&](float tau, int count) {
    float s = std::clamp((tau - tau0) * inv_dtau, 0.0f, std::max(0.0f, s_max));
    const int i = std::min(static_cast<int>(s), std::max(0, last_entry - 1));
    const float f = last_entry > 0 ? s - static_cast<float>(i) : 0.0f;
    const float* e0 = table + static_cast<size_t>(i) * kTableStride;
    const float* e1 = last_entry > 0 ? e0 + kTableStride : e0;
    for (int k = 0; k < count; ++k) pose[k] = e0[k] + f * (e1[k] - e0[k]);
  };

  int m = 0, good = 0;
  double r2_sum = 0, i_sum = 0, i2_sum = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3f p(ref.x[i], ref.y[i], ref.z[i]);
    const Eigen::Vector3f q0 = R * p + t;
    if (!(q0.z() > 1e-6f)) continue;
    float yn = q0.y() / q0.z();
    float tau = 0;
    Eigen::Vector3f q = q0;
    bool ok = true;
    // Fixed point on the row (rs_projection.h).
    for (int it = 0; it < iterations; ++it) {
      tau = ra + rb * yn;
      interpolate(tau, 12);
      q.x() = pose[0] * q0.x() + pose[1] * q0.y() + pose[2] * q0.z() - pose[9];
      q.y() = pose[3] * q0.x() + pose[4] * q0.y() + pose[5] * q0.z() - pose[10];
      q.z() = pose[6] * q0.x() + pose[7] * q0.y() + pose[8] * q0.z() - pose[11];
      if (!(q.z() > 1e-6f)) {
        ok = false;
        break;
      }
      yn = q.y() / q.z();
    }
    if (!ok) continue;
    const float iz = 1.0f / q.z();
    const float xn = q.x() * iz;
    yn = q.y() * iz;
    const float u = fx * xn + cx, v = fy * yn + cy;
    if (!(u > 1.0f && v > 1.0f && u < u_max && v < v_max)) continue;
    float s[3];
    {
      // frame.Sample() with 4-float arithmetic on the interleaved (I, gx, gy, 0).
      using A4 = Eigen::Array4f;
      using MapA4 = Eigen::Map<const A4>;
      const int ix = static_cast<int>(u), iy = static_cast<int>(v);
      const float wx = u - ix, wy = v - iy;
      const float* p0 = igg + 4 * (static_cast<size_t>(iy) * frame.width + ix);
      const float* p1 = p0 + row4;
      const A4 sv = (1.0f - wy) * ((1.0f - wx) * MapA4(p0) + wx * MapA4(p0 + 4)) +
                    wy * ((1.0f - wx) * MapA4(p1) + wx * MapA4(p1 + 4));
      s[0] = sv[0];
      s[1] = sv[1];
      s[2] = sv[2];
    }
    // Invalid pixels (non-finite samples) are dropped like points outside the image.
    if (!std::isfinite(s[0] + s[1] + s[2])) continue;
    const float intensity = ref.intensity[i];
    const float r = a_gain * intensity + b_off - s[0];  // eq. 2.17
    good += (r * r < diff_c + diff_g * (s[1] * s[1] + s[2] * s[2])) ? 1 : 0;
    r2_sum += r * r;
    i_sum += intensity;
    i2_sum += static_cast<double>(intensity) * intensity;

    // Derivatives at the last fixed-point row (J_l interpolated at the same τ).
    interpolate(tau, 21);
    const Eigen::Map<const Eigen::Matrix<float, 3, 3, Eigen::RowMajor>> Rt(pose);
    const Eigen::Map<const Eigen::Matrix<float, 3, 3, Eigen::RowMajor>> Jl(pose + 12);
    const float gx = fx * s[1], gy = fy * s[2];
    const Eigen::Vector3f a0(iz, 0.0f, -xn * iz), a1(0.0f, iz, -yn * iz);  // rows of ∂n/∂q
    const Eigen::Vector3f A0 = Rt.transpose() * a0, A1 = Rt.transpose() * a1;
    const Eigen::Vector3f dq_dtau = -vel_w.cross(q) - Rt * vel_v;
    const float dx_dtau = a0.dot(dq_dtau), dy_dtau = a1.dot(dq_dtau);
    const float inv_denom = 1.0f / (1.0f - rb * dy_dtau);
    // Row of ∂I/∂θ at fixed τ, then the row dependence: J' = G_x dx + G_y dy with
    // dy = ∂y/∂θ / denom, dx = ∂x/∂θ + ∂x/∂τ b dy.
    const float cy_ = gy * inv_denom + gx * dx_dtau * rb * inv_denom;  // weight of ∂y/∂θ
    const Eigen::Vector3f B = gx * A0 + cy_ * A1;                      // (∂n/∂q Rt) combined
    const Eigen::Vector3f Bq = gx * a0 + cy_ * a1;                     // ∂n/∂q combined
    const Eigen::Vector3f rot = q0.cross(B);                           // −B [q0]×
    const Eigen::Vector3f w_row = Jl.transpose() * Bq.cross(q) * tau;  // τ (B_q × q)ᵀ J_l
    jac[0][m] = B.x();
    jac[1][m] = B.y();
    jac[2][m] = B.z();
    jac[3][m] = rot.x();
    jac[4][m] = rot.y();
    jac[5][m] = rot.z();
    jac[6][m] = -tau * B.x();
    jac[7][m] = -tau * B.y();
    jac[8][m] = -tau * B.z();
    jac[9][m] = w_row.x();
    jac[10][m] = w_row.y();
    jac[11][m] = w_row.z();
    jac[12][m] = -intensity;
    jac[13][m] = -1.0f;
    // ∂r/∂D (eq. 2.16's weight) with the row camera's translation, row dependence neglected.
    const Eigen::Vector3f t_eff = Rt * t - Eigen::Vector3f(pose[9], pose[10], pose[11]);
    drdd_[m] = (gx * (t_eff.x() - t_eff.z() * xn) + gy * (t_eff.y() - t_eff.z() * yn)) * iz /
               ref.idepth[i];
    res_[m] = r;
    var_[m] = ref.idepth_var[i];
    ikf_[m] = intensity;
    ++m;
  }
  NormalEquations ne;
  ne.dim = with_affine ? 14 : 12;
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
  for (int i = 0; i < m; ++i) mask_[i] = 1.0f;
  for (int i = m; i < m_padded; ++i) {
    for (float* j : jac) j[i] = 0.0f;
    res_[i] = drdd_[i] = var_[i] = ikf_[i] = 0.0f;
    mask_[i] = 0.0f;
  }
  AccumulatorInputs in{};
  for (int k = 0; k < 14; ++k) in.jac[k] = jac[k];
  in.res = res_.data();
  in.drdd = drdd_.data();
  in.var = var_.data();
  in.mask = mask_.data();
  in.n_padded = m_padded;
  in.two_sigma_i_sq = static_cast<float>(o.two_sigma_i_sq);
  in.var_weight = static_cast<float>(o.var_weight);
  in.huber_k = static_cast<float>(o.huber_k);
  if (with_affine) {
    Accumulate<14>(in, &ne.H, &ne.g, &ne.cost_sum);
  } else {
    Accumulate<12>(in, &ne.H, &ne.g, &ne.cost_sum);
  }
  return ne;
}

RsTrackingResult RsSE3Tracker::Track(const TrackingReference& reference, const TrackingFrame& frame,
                                     const RollingShutterTiming& timing, const SE3& T_kf_f_guess,
                                     const Vec6& velocity_guess, const Vec6& velocity_prior,
                                     const AffineBrightness& affine_guess) {
  const SE3Tracker::Options& o = options_.base;
  if (reference.num_levels() <= o.coarsest_level || frame.num_levels() <= o.coarsest_level) {
    throw InputError("", 0, "RS tracker: the pyramids have fewer levels than coarsest_level + 1");
  }
  if (frame.level(0).width != reference.camera().width ||
      frame.level(0).height != reference.camera().height) {
    throw InputError("", 0, "RS tracker: frame and keyframe differ in size");
  }
  for (int l = o.finest_level; l <= o.coarsest_level; ++l) {
    if (frame.level(l).empty()) {
      throw InputError("", 0, "RS tracker: frame pyramid lacks level " + std::to_string(l));
    }
  }
  if (!timing.Problem().empty()) throw InputError("", 0, "RS tracker: " + timing.Problem());
  const RowTimeModel rows = RowTimeModel::From(timing, reference.camera());

  RsTrackingResult out;
  SE3TrackingResult& result = out.tracking;
  SE3 T_f_kf = T_kf_f_guess.Inverse();
  Vec6 nu = velocity_guess;
  AffineBrightness ab = affine_guess;
  const int dim = o.estimate_affine ? 14 : 12;
  Vec6 prior_w;
  prior_w << Eigen::Vector3d::Constant(options_.velocity_prior_weight_v),
      Eigen::Vector3d::Constant(options_.velocity_prior_weight_w);
  auto prior_cost = [&](const Vec6& x) {
    return 0.5 * (prior_w.array() * (x - velocity_prior).array().square()).sum();
  };
  auto finish_lost = [&](TrackingLoss why) {
    result.T_kf_f = Finite(T_f_kf) ? T_f_kf.Inverse() : T_kf_f_guess;
    out.velocity = nu.allFinite() ? nu : velocity_guess;
    result.affine = ab;
    result.lost = true;
    result.loss = why;
    result.final_cost = std::numeric_limits<double>::infinity();
    return out;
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
    const double level_cpu0 = ThreadCpuSeconds();
    SE3TrackingLevelStats st;
    st.level = lvl;
    ne = Evaluate(rl, fl, rows, T_f_kf, nu, ab);
    ++st.evaluations;
    if (too_few(ne, lvl)) {
      result.levels.push_back(st);
      return finish_lost(TrackingLoss::kDiverged);
    }
    // Acceptance compares the data cost plus the prior, per residual.
    double last_cost = (ne.cost_sum + prior_cost(nu)) / ne.num_residuals;
    st.initial_cost = ne.cost_sum / ne.num_residuals;
    double lambda = o.lambda_initial;
    bool converged = false;
    for (int it = 0; it < o.max_iterations[lvl] && !converged; ++it) {
      for (int tries = 1;; ++tries) {
        // Dynamic size bounded by 14: no heap allocation per step.
        using MatX14 = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 14, 14>;
        using VecX14 = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 14, 1>;
        MatX14 A0 = ne.H.topLeftCorner(dim, dim);
        VecX14 b = -ne.g.head(dim);
        for (int k = 0; k < 6; ++k) {
          A0(6 + k, 6 + k) += prior_w(k);
          b(6 + k) -= prior_w(k) * (nu(k) - velocity_prior(k));
        }
        MatX14 A = A0;
        const double tiny = 1e-12 * std::max(A.diagonal().maxCoeff(), 1e-30);
        for (int d = 0; d < dim; ++d) A(d, d) = A(d, d) * (1.0 + lambda) + tiny;
        const VecX14 delta = A.ldlt().solve(b);
        if (!delta.allFinite()) {
          ++st.iterations;
          result.levels.push_back(st);
          return finish_lost(TrackingLoss::kDiverged);
        }
        // As SE3Tracker (Options::predicted_convergence): the Gauss–Newton model of data cost
        // plus prior predicts a decrease bᵀδ − ½ δᵀA₀δ; below the convergence test's margin
        // the step is not evaluated.
        if (o.predicted_convergence &&
            b.dot(delta) - 0.5 * delta.dot(A0 * delta) <=
                (1.0 - o.convergence_eps[lvl]) * last_cost * ne.num_residuals) {
          converged = true;
          break;
        }
        ++st.iterations;
        const SE3 T_new = SE3::Exp(delta.head<6>()) * T_f_kf;
        const Vec6 nu_new = nu + delta.segment<6>(6);
        AffineBrightness ab_new = ab;
        if (dim == 14) {
          ab_new.a += delta(12);
          ab_new.b += delta(13);
        }
        NormalEquations ne_new = Evaluate(rl, fl, rows, T_new, nu_new, ab_new);
        ++st.evaluations;
        const double cost_new = too_few(ne_new, lvl)
                                    ? INFINITY
                                    : (ne_new.cost_sum + prior_cost(nu_new)) / ne_new.num_residuals;
        if (cost_new < last_cost) {
          T_f_kf = T_new;
          nu = nu_new;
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
    st.final_cost = ne.cost_sum / ne.num_residuals;
    st.num_residuals = ne.num_residuals;
    st.good = ne.good;
    st.bad = ne.bad;
    st.time_s = level_time.ElapsedSeconds();
    st.cpu_time_s = ThreadCpuSeconds() - level_cpu0;
    result.levels.push_back(st);
  }

  if (!Finite(T_f_kf) || !nu.allFinite()) return finish_lost(TrackingLoss::kDiverged);
  const TrackingFrameLevel& fine = frame.level(o.finest_level);
  result.T_kf_f = T_f_kf.Inverse();
  out.velocity = nu;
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
  return out;
}

}  // namespace rsslam

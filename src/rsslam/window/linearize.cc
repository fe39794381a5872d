#include "rsslam/window/linearize.h"

#include <algorithm>
#include <cmath>
#include <thread>
#include <utility>
#include <vector>

#include "rsslam/window/projection.h"

namespace rsslam::window {
namespace {

// Whether any of dimensions kDims lies in [first, last).
template <size_t N, const std::array<int, N>& kDims>
constexpr bool HasDimIn(int first, int last) {
  for (const int d : kDims) {
    if (d >= first && d < last) return true;
  }
  return false;
}

// The sums one observation adds to the normal equations (host h, target t, depth d), over the
// N collected frame dimensions kDims. Every pattern pixel's Jacobian is A z_q with
// z_q = (g_x, g_y, e^(a_t−a_h)(I_h − b_h), 1) and A fixed per observation (the centre's geometry,
// the affine terms), so Σ w J Jᵀ = A (Σ w z zᵀ) Aᵀ: the pattern is summed in 4×4 (2×2 when no
// affine dimension is collected) and mapped to the frames' blocks once.
template <size_t N, const std::array<int, N>& kDims>
struct ObservationSums {
  using MatN = Eigen::Matrix<double, N, N>;
  using VecN = Eigen::Matrix<double, N, 1>;
  // Without an affine dimension only z's gradient entries meet a collected one: A is N×2 and
  // only S's 2×2 corner is needed (the same sums: the other columns multiply zeros).
  static constexpr int kZ = HasDimIn<N, kDims>(kAffineDims, kFrameDim) ? 4 : 2;
  // The projection's derivatives these sums read.
  static constexpr Derivatives kDerivatives = HasDimIn<N, kDims>(kVelocityDims, kAffineDims)
                                                  ? Derivatives::kPoseVelocity
                                                  : Derivatives::kPose;
  using MatZ = Eigen::Matrix<double, kZ, kZ>;
  using VecZ = Eigen::Matrix<double, kZ, 1>;
  using MatNZ = Eigen::Matrix<double, N, kZ>;
  // Add assigns every block: zeroing them first, for every observation, showed in the profile.
  MatN H_hh, H_tt, H_ht;
  VecN b_h, b_t, H_hd, H_td;
  double H_dd = 0, b_d = 0;
  int residuals = 0;

  // A's rows for the collected dimensions of one side: the projection's pixel derivatives, and
  // ∂r/∂a = ±e^(a_t−a_h)(I_h − b_h) (z's third entry), ∂r/∂b = `db` (its fourth).
  static MatNZ Rows(const Eigen::Matrix<double, 2, 12>& d_pixel, double da, double db) {
    if constexpr (kZ == 2 && kIsPrefix<N, kDims>) {
      return d_pixel.template leftCols<N>().transpose();
    } else {
      MatNZ A = MatNZ::Zero();
      for (size_t i = 0; i < N; ++i) {
        const int d = kDims[i];
        if (d < kAffineDims) {
          A(i, 0) = d_pixel(0, d);
          A(i, 1) = d_pixel(1, d);
        } else if constexpr (kZ == 4) {
          A(i, d == kAffineDims ? 2 : 3) = d == kAffineDims ? da : db;
        }
      }
      return A;
    }
  }

  static VecZ Z(const PixelResidual& r) {
    if constexpr (kZ == 4) {
      return {r.gx, r.gy, r.host, 1.0};
    } else {
      return {r.gx, r.gy};
    }
  }

  void Add(const Projection& jac, double ea, const PixelResidual res[kPatternSize]) {
    MatZ S = MatZ::Zero();
    VecZ s = VecZ::Zero();
    for (int q = 0; q < kPatternSize; ++q) {
      const VecZ z = Z(res[q]);
      S.noalias() += res[q].weight * z * z.transpose();
      s += (res[q].weight * res[q].r) * z;
    }
    const MatNZ A_h = Rows(jac.d_host, 1.0, ea), A_t = Rows(jac.d_target, -1.0, -1.0);
    VecZ a_d = VecZ::Zero();
    a_d.template head<2>() = jac.d_idepth;
    // Coefficient-wise products: at these sizes Eigen's blocked GEMM costs more than it saves.
    const MatNZ SA_h = A_h.lazyProduct(S), SA_t = A_t.lazyProduct(S);
    H_hh = SA_h.lazyProduct(A_h.transpose());
    H_tt = SA_t.lazyProduct(A_t.transpose());
    H_ht = SA_h.lazyProduct(A_t.transpose());
    b_h = A_h * s;
    b_t = A_t * s;
    H_hd = SA_h * a_d;
    H_td = SA_t * a_d;
    H_dd = a_d.dot(S * a_d);
    b_d = a_d.dot(s);
    residuals = kPatternSize;
  }

  static VecF Expand(const VecN& v) {
    if constexpr (N == kFrameDim) {
      return v;
    } else if constexpr (kIsPrefix<N, kDims>) {
      VecF out;
      out.template head<N>() = v;
      out.template tail<kFrameDim - N>().setZero();
      return out;
    } else {
      VecF out = VecF::Zero();
      for (size_t i = 0; i < N; ++i) out(kDims[i]) = v(i);
      return out;
    }
  }

  // Adds the frames' blocks to the system at frames h and t.
  void ScatterFrames(int h, int t, NormalEquations* ne) const {
    const int H = h * kFrameDim, T = t * kFrameDim;
    if constexpr (kIsPrefix<N, kDims>) {
      ne->H.block<N, N>(H, H) += H_hh;
      ne->H.block<N, N>(T, T) += H_tt;
      ne->H.block<N, N>(H, T) += H_ht;
      ne->H.block<N, N>(T, H) += H_ht.transpose();
      ne->b.segment<N>(H) += b_h;
      ne->b.segment<N>(T) += b_t;
    } else {
      for (size_t j = 0; j < N; ++j) {
        for (size_t i = 0; i < N; ++i) {
          ne->H(H + kDims[i], H + kDims[j]) += H_hh(i, j);
          ne->H(T + kDims[i], T + kDims[j]) += H_tt(i, j);
          ne->H(H + kDims[i], T + kDims[j]) += H_ht(i, j);
          ne->H(T + kDims[i], H + kDims[j]) += H_ht(j, i);
        }
        ne->b(H + kDims[j]) += b_h(j);
        ne->b(T + kDims[j]) += b_t(j);
      }
    }
  }
};

FramePose Current(const WindowFrame& f) { return {f.T_W_k, f.velocity}; }
FramePose Linearisation(const WindowFrame& f) {
  return f.fej ? FramePose{f.T_W_k_fej, f.velocity_fej} : Current(f);
}

// A target frame's poses as its projections need them, at the current state and at the
// linearisation point (the first estimate under FEJ).
struct TargetSide {
  explicit TargetSide(const WindowFrame& f)
      : current(Current(f)), linearisation(Linearisation(f)) {}
  TargetPose current, linearisation;
};
std::vector<TargetSide> TargetSides(const std::vector<WindowFrame>& frames) {
  std::vector<TargetSide> sides;
  sides.reserve(frames.size());
  for (const WindowFrame& f : frames) sides.emplace_back(f);
  return sides;
}

// Huber on the grey-level residual: its energy and its IRLS weight.
void Huber(double r, double k, double* energy, double* weight) {
  const double a = std::abs(r);
  *energy = a <= k ? 0.5 * r * r : k * (a - 0.5 * k);
  *weight = a <= k ? 1.0 : k / a;
}

// Whether an observation of this energy is active (counts in the window's energy).
bool IsInlier(double energy, const WindowOptions& o) {
  return energy <= o.outlier_energy * kPatternSize;
}

// Point p's host side, which all its targets share: its centre's world point at the current
// state (with derivatives when linearising a host not under FEJ), at the first estimate (a host
// under FEJ), and its right and lower neighbours' for the pattern's affine map.
struct HostSide {
  HostPoint centre, centre_fej, right, below;
};

HostSide HostSideOf(const WindowGeometry& g, const WindowPoint& p, const WindowFrame& h,
                    Derivatives d) {
  HostSide s;
  s.centre =
      HostRay(g.camera, g.rows, Current(h), p.u, p.v, p.idepth, h.fej ? Derivatives::kNone : d);
  if (d != Derivatives::kNone && h.fej) {
    s.centre_fej = HostRay(g.camera, g.rows, Linearisation(h), p.u, p.v, p.idepth, d);
  }
  s.right = HostRay(g.camera, g.rows, Current(h), p.u + 1, p.v, p.idepth, Derivatives::kNone);
  s.below = HostRay(g.camera, g.rows, Current(h), p.u, p.v + 1, p.idepth, Derivatives::kNone);
  return s;
}

// PatternPixels from the host side.
bool PixelsFrom(const WindowGeometry& g, const HostSide& hs, const TargetPose& t,
                const Projection& centre, Eigen::Vector2d out[kPatternSize]) {
  const Projection pu = ProjectHostPoint(g.camera, g.rows, hs.right, t, Derivatives::kNone, 2,
                                         centre.tau_target, &centre.R_target);
  const Projection pv = ProjectHostPoint(g.camera, g.rows, hs.below, t, Derivatives::kNone, 2,
                                         centre.tau_target, &centre.R_target);
  if (!pu.valid || !pv.valid) return false;
  const Eigen::Vector2d du = pu.pixel - centre.pixel, dv = pv.pixel - centre.pixel;
  for (int q = 0; q < kPatternSize; ++q) {
    out[q] = centre.pixel + kPattern[q][0] * du + kPattern[q][1] * dv;
  }
  return true;
}

// EvaluatePatternResiduals from the host side; `jac`, when given, gets derivatives `d`.
bool ResidualsFrom(const WindowGeometry& g, const WindowOptions& o, const WindowPoint& p,
                   const HostSide& hs, const WindowFrame& h, const WindowFrame& t,
                   const TargetSide& ts, Derivatives d, Projection* jac,
                   PixelResidual out[kPatternSize]) {
  const bool fej = h.fej || t.fej;
  const Projection centre = ProjectHostPoint(g.camera, g.rows, hs.centre, ts.current,
                                             jac != nullptr && !fej ? d : Derivatives::kNone);
  if (!centre.valid) return false;
  if (jac) {
    *jac = fej ? ProjectHostPoint(g.camera, g.rows, h.fej ? hs.centre_fej : hs.centre,
                                  ts.linearisation, d)
               : centre;
  }
  const double ea = std::exp(t.a - h.a);
  Eigen::Vector2d pattern[kPatternSize];
  if (!PixelsFrom(g, hs, ts.current, centre, pattern)) return false;
  for (const Eigen::Vector2d& px : pattern) {
    if (!t.image.Inside(px.x(), px.y(), 0)) return false;
    t.image.Prefetch(px.x(), px.y());
  }
  for (int q = 0; q < kPatternSize; ++q) {
    const Eigen::Vector2d& px = pattern[q];
    const Eigen::Vector3f s = t.image.Sample(px.x(), px.y());
    PixelResidual& r = out[q];
    r.host = ea * (p.host_intensity[q] - h.b);
    r.r = s[0] - t.b - r.host;
    r.gx = s[1];
    r.gy = s[2];
    double hw = 0;
    Huber(r.r, o.huber_grey, &r.energy, &hw);
    r.energy *= p.gradient_weight[q];
    r.weight = p.gradient_weight[q] * hw;
  }
  return true;
}

// Point p's pattern in frame t: its energy (−1 when it leaves the image or the camera) and,
// with `sums`, its normal equations.
template <typename Sums>
double Observation(const WindowGeometry& g, const WindowOptions& o, const WindowPoint& p,
                   const HostSide& hs, const WindowFrame& h, const WindowFrame& t,
                   const TargetSide& ts, Sums* sums) {
  PixelResidual res[kPatternSize];
  Projection jac;
  if (!ResidualsFrom(g, o, p, hs, h, t, ts, Sums::kDerivatives, sums ? &jac : nullptr, res)) {
    return -1;
  }
  double energy = 0;
  for (const PixelResidual& q : res) energy += q.energy;
  if (sums) sums->Add(jac, std::exp(t.a - h.a), res);
  return energy;
}

// Adds one observation's sums to the frames' system and to the point's block.
template <typename Sums>
void Scatter(const Sums& s, int h, int t, NormalEquations* ne, VecF* H_hd, PointBlock* pb) {
  s.ScatterFrames(h, t, ne);
  *H_hd += Sums::Expand(s.H_hd);
  pb->H_fd.emplace_back(t, Sums::Expand(s.H_td));
  pb->H_dd += s.H_dd;
  pb->b_d += s.b_d;
  ne->residuals += s.residuals;
}

// One point's energy: its active observations and its depth prior; with `ne`, its normal
// equations over the dimensions of Sums. With `select`, the observations its target mask allows
// are tested (IsInlier) and *select gets the active ones: ActiveObservations is that pass.
template <typename Sums>
double PointEnergy(const std::vector<WindowFrame>& frames, const std::vector<TargetSide>& targets,
                   const WindowPoint& p, int index, uint64_t active, const WindowGeometry& g,
                   const WindowOptions& o, NormalEquations* ne, uint64_t* select = nullptr) {
  if (select) {
    active = p.target_mask;
    *select = 0;
  }
  const double dr = p.idepth - p.idepth_prior;
  double energy = 0.5 * p.prior_weight * dr * dr;
  PointBlock pb;  // filled only with `ne`: an energy pass allocates nothing per point
  VecF H_hd = VecF::Zero();
  if (ne) {
    pb.H_fd.reserve(frames.size());
    pb.point = index;
    pb.H_dd = p.prior_weight;
    pb.b_d = p.prior_weight * dr;
  }
  const HostSide hs =
      HostSideOf(g, p, frames[p.host], ne ? Sums::kDerivatives : Derivatives::kNone);
  for (int t = 0; t < static_cast<int>(frames.size()); ++t) {
    if (t == p.host || !((active >> t) & 1u)) continue;
    Sums sums;
    const double e =
        Observation(g, o, p, hs, frames[p.host], frames[t], targets[t], ne ? &sums : nullptr);
    if (e < 0) continue;
    if (select) {
      if (!IsInlier(e, o)) continue;
      *select |= uint64_t{1} << t;
    }
    energy += e;
    if (ne) Scatter(sums, p.host, t, ne, &H_hd, &pb);
  }
  if (ne) {
    pb.H_fd.emplace_back(p.host, H_hd);
    ne->points.push_back(std::move(pb));
  }
  return energy;
}

// Adds the frames' system and the point blocks of `part` (another range of points) to `ne`.
void Append(NormalEquations&& part, NormalEquations* ne) {
  ne->H += part.H;
  ne->b += part.b;
  ne->residuals += part.residuals;
  for (PointBlock& pb : part.points) ne->points.push_back(std::move(pb));
}

// Every point's energy (PointEnergy); with `select`, also which observations are active. The
// points are split into WindowOptions::num_threads contiguous ranges, each summed on its own
// and added in range order: the result depends on the thread count, never on the scheduling.
template <typename Sums>
double PointsEnergy(const std::vector<WindowFrame>& frames, const std::vector<WindowPoint>& points,
                    const std::vector<uint64_t>& active, const WindowGeometry& g,
                    const WindowOptions& o, NormalEquations* ne,
                    std::vector<uint64_t>* select = nullptr) {
  constexpr int kMinPointsPerThread = 64;  // below, a thread costs more than it saves
  if (select) select->assign(points.size(), 0);
  const std::vector<TargetSide> targets = TargetSides(frames);
  const int n = std::clamp(static_cast<int>(points.size()) / kMinPointsPerThread, 1,
                           std::max(1, o.num_threads));
  std::vector<NormalEquations> parts(ne ? n - 1 : 0);
  for (NormalEquations& part : parts) part.Reset(static_cast<int>(frames.size()), ne->dims);
  std::vector<double> energies(n, 0.0);
  auto run = [&](int t) {
    NormalEquations* out = ne && t > 0 ? &parts[t - 1] : ne;
    const size_t begin = points.size() * t / n, end = points.size() * (t + 1) / n;
    for (size_t i = begin; i < end; ++i) {
      energies[t] += PointEnergy<Sums>(frames, targets, points[i], static_cast<int>(i),
                                       select ? 0 : active[i], g, o, out,
                                       select ? &(*select)[i] : nullptr);
    }
  };
  std::vector<std::thread> threads;
  for (int t = 1; t < n; ++t) threads.emplace_back(run, t);
  run(0);
  for (std::thread& thread : threads) thread.join();
  double energy = 0;
  for (const double e : energies) energy += e;
  for (NormalEquations& part : parts) Append(std::move(part), ne);
  return energy;
}

// The sums over DimSet's dimensions.
template <size_t N, const std::array<int, N>& kDims>
ObservationSums<N, kDims> SumsOver(DimSet<N, kDims>);

// PhotometricEnergy's passes, over the dimensions `ne` collects.
double Linearize(const std::vector<WindowFrame>& frames, const std::vector<WindowPoint>& points,
                 const std::vector<uint64_t>& active, const WindowGeometry& g,
                 const WindowOptions& o, NormalEquations* ne, std::vector<uint64_t>* select) {
  ne->points.reserve(points.size());
  ne->energy = DispatchDims(ne->dims, [&](auto dims) {
    return PointsEnergy<decltype(SumsOver(dims))>(frames, points, active, g, o, ne, select);
  });
  return ne->energy;
}

// The sums of an energy pass, which collects nothing (any dimension set would do).
using NoSums = ObservationSums<kFrameDim, kEveryDim>;

}  // namespace

bool PatternPixels(const WindowGeometry& g, const WindowPoint& p, const WindowFrame& h,
                   const WindowFrame& t, const Projection& centre,
                   Eigen::Vector2d out[kPatternSize]) {
  return PixelsFrom(g, HostSideOf(g, p, h, Derivatives::kNone), Current(t), centre, out);
}

bool EvaluatePatternResiduals(const WindowGeometry& g, const WindowOptions& o, const WindowPoint& p,
                              const WindowFrame& h, const WindowFrame& t, Projection* jac,
                              PixelResidual out[kPatternSize]) {
  const Derivatives d = jac ? Derivatives::kPoseVelocity : Derivatives::kNone;
  return ResidualsFrom(g, o, p, HostSideOf(g, p, h, d), h, t, TargetSide(t), d, jac, out);
}

bool EvaluatePattern(const WindowGeometry& g, const WindowOptions& o, const WindowPoint& p,
                     const WindowFrame& h, const WindowFrame& t, bool jacobians,
                     PatternResidual out[kPatternSize]) {
  Projection jac;
  PixelResidual pixels[kPatternSize];
  if (!EvaluatePatternResiduals(g, o, p, h, t, jacobians ? &jac : nullptr, pixels)) return false;
  for (int q = 0; q < kPatternSize; ++q) static_cast<PixelResidual&>(out[q]) = pixels[q];
  if (!jacobians) return true;
  const double ea = std::exp(t.a - h.a);
  for (int q = 0; q < kPatternSize; ++q) {
    PatternResidual& r = out[q];
    const Eigen::RowVector2d grad(r.gx, r.gy);
    r.J_h.head<12>() = grad * jac.d_host;
    r.J_t.head<12>() = grad * jac.d_target;
    r.J_h(kAffineDims) = r.host;
    r.J_h(kAffineDims + 1) = ea;
    r.J_t(kAffineDims) = -r.host;
    r.J_t(kAffineDims + 1) = -1.0;
    r.J_d = grad.dot(jac.d_idepth);
  }
  return true;
}

std::vector<uint64_t> ActiveObservations(const std::vector<WindowFrame>& frames,
                                         const std::vector<WindowPoint>& points,
                                         const WindowGeometry& geometry,
                                         const WindowOptions& options) {
  std::vector<uint64_t> active;
  PointsEnergy<NoSums>(frames, points, {}, geometry, options, nullptr, &active);
  return active;
}

double PhotometricEnergy(const std::vector<WindowFrame>& frames,
                         const std::vector<WindowPoint>& points,
                         const std::vector<uint64_t>& active, const WindowGeometry& geometry,
                         const WindowOptions& options, NormalEquations* ne) {
  if (!ne) return PointsEnergy<NoSums>(frames, points, active, geometry, options, nullptr);
  return Linearize(frames, points, active, geometry, options, ne, nullptr);
}

double SelectAndLinearize(const std::vector<WindowFrame>& frames,
                          const std::vector<WindowPoint>& points, const WindowGeometry& geometry,
                          const WindowOptions& options, std::vector<uint64_t>* active,
                          NormalEquations* ne) {
  return Linearize(frames, points, {}, geometry, options, ne, active);
}

}  // namespace rsslam::window

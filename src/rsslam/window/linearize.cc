#include "rsslam/window/linearize.h"

#include <cmath>

#include "rsslam/window/projection.h"

namespace rsslam::window {
namespace {

// The sums one observation adds to the normal equations (host h, target t, depth d).
struct ObservationSums {
  MatF H_hh = MatF::Zero(), H_tt = MatF::Zero(), H_ht = MatF::Zero();
  VecF b_h = VecF::Zero(), b_t = VecF::Zero(), H_hd = VecF::Zero(), H_td = VecF::Zero();
  double H_dd = 0, b_d = 0;
  int residuals = 0;

  void Add(const VecF& J_h, const VecF& J_t, double J_d, double r, double w) {
    H_hh.noalias() += w * J_h * J_h.transpose();
    H_tt.noalias() += w * J_t * J_t.transpose();
    H_ht.noalias() += w * J_h * J_t.transpose();
    b_h += (w * r) * J_h;
    b_t += (w * r) * J_t;
    H_hd += (w * J_d) * J_h;
    H_td += (w * J_d) * J_t;
    H_dd += w * J_d * J_d;
    b_d += w * J_d * r;
    ++residuals;
  }
};

FramePose Current(const WindowFrame& f) { return {f.T_W_k, f.velocity}; }
FramePose Linearisation(const WindowFrame& f) {
  return f.fej ? FramePose{f.T_W_k_fej, f.velocity_fej} : Current(f);
}

// Huber on the grey-level residual: its energy and its IRLS weight.
void Huber(double r, double k, double* energy, double* weight) {
  const double a = std::abs(r);
  *energy = a <= k ? 0.5 * r * r : k * (a - 0.5 * k);
  *weight = a <= k ? 1.0 : k / a;
}

// Point p's pattern in frame t: its energy (−1 when it leaves the image or the camera) and,
// with `sums`, its normal equations.
double Observation(const WindowGeometry& g, const WindowOptions& o, const WindowPoint& p,
                   const WindowFrame& h, const WindowFrame& t, ObservationSums* sums) {
  PatternResidual res[kPatternSize];
  if (!EvaluatePattern(g, o, p, h, t, sums != nullptr, res)) return -1;
  double energy = 0;
  for (const PatternResidual& q : res) {
    energy += q.energy;
    if (sums) sums->Add(q.J_h, q.J_t, q.J_d, q.r, q.weight);
  }
  return energy;
}

// Adds one observation's sums to the frames' system and to the point's block.
void Scatter(const ObservationSums& s, int h, int t, NormalEquations* ne, VecF* H_hd,
             PointBlock* pb) {
  const int H = h * kFrameDim, T = t * kFrameDim;
  ne->H.block<kFrameDim, kFrameDim>(H, H) += s.H_hh;
  ne->H.block<kFrameDim, kFrameDim>(T, T) += s.H_tt;
  ne->H.block<kFrameDim, kFrameDim>(H, T) += s.H_ht;
  ne->H.block<kFrameDim, kFrameDim>(T, H) += s.H_ht.transpose();
  ne->b.segment<kFrameDim>(H) += s.b_h;
  ne->b.segment<kFrameDim>(T) += s.b_t;
  *H_hd += s.H_hd;
  pb->H_fd.emplace_back(t, s.H_td);
  pb->H_dd += s.H_dd;
  pb->b_d += s.b_d;
  ne->residuals += s.residuals;
}

// One point's energy: its active observations and its depth prior.
double PointEnergy(const std::vector<WindowFrame>& frames, const WindowPoint& p, int index,
                   uint64_t active, const WindowGeometry& g, const WindowOptions& o,
                   NormalEquations* ne) {
  const double dr = p.idepth - p.idepth_prior;
  double energy = 0.5 * p.prior_weight * dr * dr;
  PointBlock pb;
  pb.point = index;
  pb.H_dd = p.prior_weight;
  pb.b_d = p.prior_weight * dr;
  VecF H_hd = VecF::Zero();
  for (int t = 0; t < static_cast<int>(frames.size()); ++t) {
    if (t == p.host || !((active >> t) & 1u)) continue;
    ObservationSums sums;
    const double e = Observation(g, o, p, frames[p.host], frames[t], ne ? &sums : nullptr);
    if (e < 0) continue;
    energy += e;
    if (ne) Scatter(sums, p.host, t, ne, &H_hd, &pb);
  }
  if (ne) {
    pb.H_fd.emplace_back(p.host, H_hd);
    ne->points.push_back(std::move(pb));
  }
  return energy;
}

}  // namespace

bool EvaluatePattern(const WindowGeometry& g, const WindowOptions& o, const WindowPoint& p,
                     const WindowFrame& h, const WindowFrame& t, bool jacobians,
                     PatternResidual out[kPatternSize]) {
  const bool fej = h.fej || t.fej;
  const Projection centre =
      ProjectPoint(g.camera, g.rows, Current(h), Current(t), p.u, p.v, p.idepth, jacobians && !fej);
  if (!centre.valid) return false;
  Projection jac = centre;
  if (jacobians && fej) {
    jac = ProjectPoint(g.camera, g.rows, Linearisation(h), Linearisation(t), p.u, p.v, p.idepth,
                       true);
  }
  const double ea = std::exp(t.a - h.a);
  for (int q = 0; q < kPatternSize; ++q) {
    Eigen::Vector2d px = centre.pixel;
    if (q != 4) {  // kPattern[4] is the centre
      const Projection pq =
          ProjectPoint(g.camera, g.rows, Current(h), Current(t), p.u + kPattern[q][0],
                       p.v + kPattern[q][1], p.idepth, false);
      if (!pq.valid) return false;
      px = pq.pixel;
    }
    if (!t.image.Inside(px.x(), px.y(), 0)) return false;
    const Eigen::Vector3f s = t.image.Sample(px.x(), px.y());
    const double ih = p.host_intensity[q] - h.b;
    PatternResidual& r = out[q];
    r.r = s[0] - t.b - ea * ih;
    double hw = 0;
    Huber(r.r, o.huber_grey, &r.energy, &hw);
    r.energy *= p.gradient_weight[q];
    r.weight = p.gradient_weight[q] * hw;
    if (!jacobians) continue;
    const Eigen::RowVector2d grad(s[1], s[2]);
    r.J_h.head<12>() = grad * jac.d_host;
    r.J_t.head<12>() = grad * jac.d_target;
    r.J_h(kAffineDims) = ea * ih;
    r.J_h(kAffineDims + 1) = ea;
    r.J_t(kAffineDims) = -ea * ih;
    r.J_t(kAffineDims + 1) = -1.0;
    r.J_d = grad.dot(jac.d_idepth);
  }
  return true;
}

std::vector<uint64_t> ActiveObservations(const std::vector<WindowFrame>& frames,
                                         const std::vector<WindowPoint>& points,
                                         const WindowGeometry& geometry,
                                         const WindowOptions& options) {
  std::vector<uint64_t> active(points.size(), 0);
  for (size_t i = 0; i < points.size(); ++i) {
    const WindowPoint& p = points[i];
    for (int t = 0; t < static_cast<int>(frames.size()); ++t) {
      if (t == p.host || !((p.target_mask >> t) & 1u)) continue;
      const double e = Observation(geometry, options, p, frames[p.host], frames[t], nullptr);
      if (e >= 0 && e <= options.outlier_energy * kPatternSize) active[i] |= uint64_t{1} << t;
    }
  }
  return active;
}

double PhotometricEnergy(const std::vector<WindowFrame>& frames,
                         const std::vector<WindowPoint>& points,
                         const std::vector<uint64_t>& active, const WindowGeometry& geometry,
                         const WindowOptions& options, NormalEquations* ne) {
  double energy = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    energy += PointEnergy(frames, points[i], static_cast<int>(i), active[i], geometry, options, ne);
  }
  if (ne) ne->energy = energy;
  return energy;
}

}  // namespace rsslam::window

#include "rsslam/window/normal_equations.h"

namespace rsslam::window {

void NormalEquations::Reset(int num_frames, FrameDims collected) {
  dims = collected;
  H.setZero(num_frames * kFrameDim, num_frames * kFrameDim);
  b.setZero(num_frames * kFrameDim);
  points.clear();
  energy = 0;
  residuals = 0;
}

void NormalEquations::AddFramePair(int a, int b_index, const VecF& J_a, const VecF& J_b, double w) {
  H.block<kFrameDim, kFrameDim>(a * kFrameDim, b_index * kFrameDim).noalias() +=
      w * J_a * J_b.transpose();
  if (a != b_index) {
    H.block<kFrameDim, kFrameDim>(b_index * kFrameDim, a * kFrameDim).noalias() +=
        w * J_b * J_a.transpose();
  }
}

namespace {

// EliminatePoints over the collected dimensions kDims (the others' rows stay as in ne.H).
template <size_t N, const std::array<int, N>& kDims>
void Eliminate(DimSet<N, kDims>, const NormalEquations& ne, double lambda, Eigen::MatrixXd* H,
               Eigen::VectorXd* b) {
  for (const PointBlock& p : ne.points) {
    const double h = p.H_dd * (1.0 + lambda);
    if (!(h > 0)) continue;
    const double inv = 1.0 / h;
    for (const auto& [f1, v1] : p.H_fd) {
      b->segment<kFrameDim>(f1 * kFrameDim) -= v1 * (inv * p.b_d);
      for (const auto& [f2, v2] : p.H_fd) {
        if constexpr (kIsPrefix<N, kDims>) {
          H->block<N, N>(f1 * kFrameDim, f2 * kFrameDim).noalias() -=
              (inv * v1.template head<N>()) * v2.template head<N>().transpose();
        } else {
          for (size_t c = 0; c < N; ++c) {
            const double v2c = v2(kDims[c]);
            for (size_t r = 0; r < N; ++r) {
              (*H)(f1 * kFrameDim + kDims[r], f2 * kFrameDim + kDims[c]) -=
                  (inv * v1(kDims[r])) * v2c;
            }
          }
        }
      }
    }
  }
}

}  // namespace

void EliminatePoints(const NormalEquations& ne, double lambda, Eigen::MatrixXd* H,
                     Eigen::VectorXd* b) {
  *H = ne.H;
  *b = ne.b;
  DispatchDims(ne.dims, [&](auto dims) { Eliminate(dims, ne, lambda, H, b); });
}

double PointStep(const PointBlock& p, const Eigen::VectorXd& dx, double lambda) {
  const double h = p.H_dd * (1.0 + lambda);
  if (!(h > 0)) return 0.0;
  double rhs = p.b_d;
  for (const auto& [f, v] : p.H_fd) rhs += v.dot(dx.segment<kFrameDim>(f * kFrameDim));
  return -rhs / h;
}

}  // namespace rsslam::window

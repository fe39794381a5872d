// The window's Gauss–Newton normal equations with the point block kept apart: the frames' dense
// block (kFrameDim per frame) and, per point, its scalar inverse-depth block and its coupling to
// the frames that see it. The point Hessian is diagonal, so the Schur complement eliminates the
// points exactly (EliminatePoints) and a step solves only the frames' system.
#pragma once

#include <Eigen/Core>
#include <array>
#include <utility>
#include <vector>

#include "rsslam/window/frame.h"

namespace rsslam::window {

struct PointBlock {
  int point = -1;
  double H_dd = 0, b_d = 0;                // ∂²E/∂ρ², ∂E/∂ρ
  std::vector<std::pair<int, VecF>> H_fd;  // (frame, ∂²E/∂x_f∂ρ)
};

// The frame dimensions the normal equations collect (Window::Free): a held dimension takes no
// step, so its rows are never read; leaving them zero saves most of the products when only the
// pose is estimated (6 of 14 dimensions).
enum class FrameDims { kAll, kPose, kPoseAffine, kPoseVelocity };

// The frame dimensions each FrameDims collects, in order.
inline constexpr std::array<int, 14> kEveryDim = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13};
inline constexpr std::array<int, 6> kPoseOnlyDims = {0, 1, 2, 3, 4, 5};
inline constexpr std::array<int, 8> kPoseAffineDims = {0, 1, 2, 3, 4, 5, 12, 13};
inline constexpr std::array<int, 12> kPoseVelocityDims = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11};
// Whether dimensions kDims are the first N of a frame's (fixed-size block operations then apply).
template <size_t N, const std::array<int, N>& kDims>
inline constexpr bool kIsPrefix = kDims[N - 1] == static_cast<int>(N) - 1;

// A set of collected dimensions as a type, for the code compiled once per set.
template <size_t N, const std::array<int, N>& kDims>
struct DimSet {};
// f(DimSet<N, kDims>{}) for the dimensions `dims` names: the one switch from FrameDims to them.
template <typename F>
decltype(auto) DispatchDims(FrameDims dims, F&& f) {
  switch (dims) {
    case FrameDims::kPose:
      return f(DimSet<6, kPoseOnlyDims>{});
    case FrameDims::kPoseAffine:
      return f(DimSet<8, kPoseAffineDims>{});
    case FrameDims::kPoseVelocity:
      return f(DimSet<12, kPoseVelocityDims>{});
    case FrameDims::kAll:
      break;
  }
  return f(DimSet<kFrameDim, kEveryDim>{});
}

struct NormalEquations {
  Eigen::MatrixXd H;  // frames × kFrameDim, both ways
  Eigen::VectorXd b;  // gradient ∂E/∂x (a step solves H δ = −b)
  std::vector<PointBlock> points;
  double energy = 0;
  int residuals = 0;
  FrameDims dims = FrameDims::kAll;

  void Reset(int num_frames, FrameDims collected = FrameDims::kAll);
  // Adds w J_a J_bᵀ for frames a and b (a == b: the diagonal block).
  void AddFramePair(int a, int b, const VecF& J_a, const VecF& J_b, double w);
};

// The frames' system with the points eliminated: H − Σ H_fd H_dd⁻¹ H_df, b − Σ H_fd H_dd⁻¹ b_d.
// `lambda` damps the point blocks (H_dd (1 + λ)) as the frames' diagonal is damped.
void EliminatePoints(const NormalEquations& ne, double lambda, Eigen::MatrixXd* H,
                     Eigen::VectorXd* b);

// Back-substitution: δρ = −(b_d + H_dfᵀ δx) / (H_dd (1 + λ)).
double PointStep(const PointBlock& p, const Eigen::VectorXd& dx, double lambda);

}  // namespace rsslam::window

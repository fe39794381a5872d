// The window's Gauss–Newton normal equations with the point block kept apart: the frames' dense
// block (kFrameDim per frame) and, per point, its scalar inverse-depth block and its coupling to
// the frames that see it. The point Hessian is diagonal, so the Schur complement eliminates the
// points exactly (EliminatePoints) and a step solves only the frames' system.
#pragma once

#include <Eigen/Core>
#include <utility>
#include <vector>

#include "rsslam/window/frame.h"

namespace rsslam::window {

struct PointBlock {
  int point = -1;
  double H_dd = 0, b_d = 0;                // ∂²E/∂ρ², ∂E/∂ρ
  std::vector<std::pair<int, VecF>> H_fd;  // (frame, ∂²E/∂x_f∂ρ)
};

struct NormalEquations {
  Eigen::MatrixXd H;  // frames × kFrameDim, both ways
  Eigen::VectorXd b;  // gradient ∂E/∂x (a step solves H δ = −b)
  std::vector<PointBlock> points;
  double energy = 0;
  int residuals = 0;

  void Reset(int num_frames);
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

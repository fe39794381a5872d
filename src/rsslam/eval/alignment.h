// Aligning an estimated trajectory to the reference before measuring errors (thesis §3.2
// "Aligning the trajectories", eqs. 3.8–3.15): the S = (s, R, t) minimising
// Σ_k |ȳ_k − (s R x_k + t)|² over associated positions x_k (estimate) and ȳ_k (reference),
// in closed form by Horn's quaternion method (Horn 1987).
//
// Scale. The thesis prints eq. 3.13 as s = Σ x'_kᵀ R ȳ'_k / Σ ȳ'_kᵀ ȳ'_k. With R mapping the
// estimate onto the reference (eq. 3.15 applies S to x_k) the matching inner product is ȳ'ᵀ R x',
// and the denominator is the reference's spread instead of the estimate's: even read with the
// rotation taken the right way round, on noise-free data ȳ' = s₀ R₀ x' the printed ratio is
// s₀ Σ|x'|² / (s₀² Σ|x'|²) = 1/s₀, the scale of the inverse map.
// We use the least-squares minimiser of eq. 3.8 for the fitted R,
//   s = Σ ȳ'_kᵀ R x'_k / Σ x'_kᵀ x'_k,
// which is Horn's asymmetric (estimate-to-reference) scale and equals Umeyama's (1991) c = tr(D S)
// / σ_x² — the scale of evo's `--correct_scale` / `-as` and of kitti-odom-eval's "7dof". Horn's
// rotation (largest eigenvector of his 4×4 matrix N) maximises Σ ȳ'ᵀ R x' over proper rotations,
// which is what Umeyama's SVD with the reflection fix computes, so the whole Sim(3) equals evo's.
#pragma once

#include <string>
#include <vector>

#include "rsslam/geometry/sim3.h"

namespace rsslam::eval {

enum class AlignmentKind {
  kSim3,        // s, R, t (monocular: the scale is unobservable)
  kSE3,         // R, t
  kNone,        // identity
  kFirstFrame,  // the rigid transform putting the first estimated pose on the first reference pose
};

const char* AlignmentName(AlignmentKind kind);  // "sim3", "se3", "none", "first"

// Horn's closed form on positions. Needs at least 3 pairs and, when rotating, points that are
// not all on one line in either set (the rotation about that line would be arbitrary): else an
// InputError naming `est_name` / `ref_name` (line 0: the file as a whole).
Sim3 AlignPositionsHorn(const std::vector<Vec3>& est, const std::vector<Vec3>& ref, bool with_scale,
                        const std::string& est_name = "", const std::string& ref_name = "");

// S_ref_est for the chosen kind from associated poses (est[k] ↔ ref[k]).
Sim3 AlignTrajectories(AlignmentKind kind, const std::vector<SE3>& est, const std::vector<SE3>& ref,
                       const std::string& est_name = "", const std::string& ref_name = "");

}  // namespace rsslam::eval

// Sim(3) pose graph over keyframes, solved with Ceres (DESIGN.md §5 "Keyframes and graph").
//
// Vertices are keyframe poses S_w_kf (keyframe-to-world). An edge (i, j) measures the relative
// pose S_i_j = S_w_i⁻¹ S_w_j (keyframe j in keyframe i's frame), as direct Sim(3) alignment
// between the two keyframes gives it, with a 7×7 information matrix in the tangent (v, ω, σ).
// The residual is r = L · Log(S_i_j_meas⁻¹ · S_w_i⁻¹ · S_w_j) with LᵀL = information, under a
// Huber loss so one wrong loop constraint cannot bend the whole map.
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

#include "rsslam/geometry/sim3.h"
#include "rsslam/util/option_spec.h"

namespace rsslam::optim {

struct PoseGraphOptions {
  int max_iterations = 50;      // Levenberg–Marquardt iterations per solve
  double huber_delta = 1.0;     // robust loss scale on whitened residuals (1 ≈ one σ)
  double function_tolerance = 1e-9;
  int num_threads = 1;          // Ceres threads (graph solves are small; 1 keeps runs repeatable)
  void Check() const;
  template <class V>
  void Visit(V& v) {
    v(max_iterations, Opt("max_iterations", "Iterations per solve").Min(1));
    v(huber_delta, Opt("huber_delta", "Robust loss scale on whitened residuals").Above(0));
    v(function_tolerance, Opt("function_tolerance", "Solver's relative cost tolerance").Above(0));
    v(num_threads, Opt("num_threads", "Solver threads").Min(1));
  }
};

struct PoseGraphEdge {
  int from = 0;  // i
  int to = 0;    // j
  Sim3 S_from_to;                     // measured S_i_j
  Mat7 information = Mat7::Identity();  // in the tangent (v, ω, σ)
};

struct PoseGraphSummary {
  int iterations = 0;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  bool usable = false;  // Ceres reached a usable solution
  std::string report;   // Ceres' one-line brief report
};

// Optimises the poses in `S_w_kf` (updated in place) given the edges. Vertices in `fixed` are
// held constant (at least one is needed for the gauge; if `fixed` is empty, the smallest id is
// fixed). Edges that name a missing vertex are an internal error.
PoseGraphSummary OptimisePoseGraph(const std::vector<PoseGraphEdge>& edges,
                                   const std::set<int>& fixed, const PoseGraphOptions& options,
                                   std::map<int, Sim3>* S_w_kf);

// Optimises only the vertices in `movable`: the edges with a movable end enter, the other
// vertices they touch are held (they fix the gauge; with none, the smallest movable id is held),
// and edges between held vertices are left out, so the cost follows the movable part alone.
PoseGraphSummary OptimisePoseGraphPart(const std::vector<PoseGraphEdge>& edges,
                                       const std::set<int>& movable,
                                       const PoseGraphOptions& options,
                                       std::map<int, Sim3>* S_w_kf);

// ‖L e‖ with LᵀL = information: an edge's error in the units of the robust loss (huber_delta).
double WhitenedErrorNorm(const PoseGraphEdge& edge, const Sim3& S_w_i, const Sim3& S_w_j);

// The residual of one edge before whitening (for tests and diagnostics).
Vec7 EdgeError(const PoseGraphEdge& edge, const Sim3& S_w_i, const Sim3& S_w_j);

}  // namespace rsslam::optim

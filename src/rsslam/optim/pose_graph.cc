#include "rsslam/optim/pose_graph.h"

#include <ceres/autodiff_cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "rsslam/optim/sim3_manifold.h"
#include "rsslam/util/error.h"

namespace rsslam::optim {
namespace {

struct RelativeSim3Cost {
  RelativeSim3Cost(const Sim3& S_i_j_meas, const Mat7& sqrt_information)
      : S_j_i_meas_(S_i_j_meas.Inverse()), sqrt_information_(sqrt_information) {}

  template <typename T>
  bool operator()(const T* S_w_i_params, const T* S_w_j_params, T* residual) const {
    const Sim3T<T> S_w_i = Sim3FromParams(S_w_i_params);
    const Sim3T<T> S_w_j = Sim3FromParams(S_w_j_params);
    const Vec7T<T> e = (S_j_i_meas_.cast<T>() * S_w_i.Inverse() * S_w_j).Log();
    Eigen::Map<Vec7T<T>> r(residual);
    r = sqrt_information_.cast<T>() * e;
    return true;
  }

  Sim3 S_j_i_meas_;
  Mat7 sqrt_information_;
};

// An information matrix made of float-accumulated tracking Hessians can come out slightly
// indefinite where a direction is barely observed: e.g. an odometry edge onto a keyframe with
// little depth, translation information 1e-5 against the rotation's 3e4 (after the 1e4 / trace
// normalisation, below the sums' rounding). Those eigenvalues are raised to 1e-9 of the largest,
// a valid near-zero weight, instead of failing the whole optimisation.
Mat7 PositiveDefinite(const Mat7& information) {
  const Mat7 sym = 0.5 * (information + information.transpose());
  const Eigen::SelfAdjointEigenSolver<Mat7> eig(sym);
  const double floor = 1e-9 * std::max(eig.eigenvalues().maxCoeff(), 1e-12);
  const Mat7 fixed = eig.eigenvectors() * eig.eigenvalues().cwiseMax(floor).asDiagonal() *
                     eig.eigenvectors().transpose();
  return 0.5 * (fixed + fixed.transpose());
}

// The edge's residual block: sqrt-information, the upper factor U with UᵀU = information.
ceres::CostFunction* NewEdgeCost(const PoseGraphEdge& e) {
  RSSLAM_CHECK_MSG(e.information.allFinite(),
                   "edge " << e.from << "->" << e.to << ": information matrix not finite");
  Eigen::LLT<Mat7> llt(e.information);
  if (llt.info() != Eigen::Success) llt.compute(PositiveDefinite(e.information));
  RSSLAM_CHECK_MSG(llt.info() == Eigen::Success,
                   "edge " << e.from << "->" << e.to
                           << ": information matrix not positive definite (diagonal "
                           << e.information.diagonal().transpose() << ")");
  const Mat7 sqrt_info = llt.matrixU();
  return new ceres::AutoDiffCostFunction<RelativeSim3Cost, 7, kSim3Ambient, kSim3Ambient>(
      new RelativeSim3Cost(e.S_from_to, sqrt_info));
}

// Solves a built problem with the options' Levenberg–Marquardt settings.
PoseGraphSummary Solve(const PoseGraphOptions& options, ceres::Problem* problem) {
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.num_threads = options.num_threads;
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary ceres_summary;
  ceres::Solve(solver_options, problem, &ceres_summary);
  PoseGraphSummary summary;
  summary.iterations = static_cast<int>(ceres_summary.iterations.size());
  summary.initial_cost = ceres_summary.initial_cost;
  summary.final_cost = ceres_summary.final_cost;
  summary.usable = ceres_summary.IsSolutionUsable();
  summary.report = ceres_summary.BriefReport();
  return summary;
}

}  // namespace

void PoseGraphOptions::Check() const { CheckOptionRanges(*this, "pose_graph."); }

Vec7 EdgeError(const PoseGraphEdge& edge, const Sim3& S_w_i, const Sim3& S_w_j) {
  return (edge.S_from_to.Inverse() * S_w_i.Inverse() * S_w_j).Log();
}

double WhitenedErrorNorm(const PoseGraphEdge& edge, const Sim3& S_w_i, const Sim3& S_w_j) {
  const Vec7 e = EdgeError(edge, S_w_i, S_w_j);
  return std::sqrt(std::max(0.0, e.dot(edge.information * e)));
}

PoseGraphSummary OptimisePoseGraph(const std::vector<PoseGraphEdge>& edges,
                                   const std::set<int>& fixed, const PoseGraphOptions& options,
                                   std::map<int, Sim3>* S_w_kf) {
  RSSLAM_CHECK(S_w_kf != nullptr);
  if (S_w_kf->empty() || edges.empty()) return OptimisePoseGraphPart({}, {}, options, S_w_kf);
  const std::set<int> gauge = fixed.empty() ? std::set<int>{S_w_kf->begin()->first} : fixed;
  std::set<int> movable;
  for (const auto& [id, S] : *S_w_kf) {
    if (!gauge.count(id)) movable.insert(id);
  }
  return OptimisePoseGraphPart(edges, movable, options, S_w_kf);
}

PoseGraphSummary OptimisePoseGraphPart(const std::vector<PoseGraphEdge>& edges,
                                       const std::set<int>& movable,
                                       const PoseGraphOptions& options,
                                       std::map<int, Sim3>* S_w_kf) {
  options.Check();
  RSSLAM_CHECK(S_w_kf != nullptr);
  PoseGraphSummary summary;
  summary.usable = true;
  std::map<int, std::array<double, kSim3Ambient>> params;
  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  const auto block = [&](int id) {  // the vertex's parameters, made on first use
    auto it = params.find(id);
    if (it == params.end()) it = params.emplace(id, Sim3Params(S_w_kf->at(id))).first;
    return it->second.data();
  };
  for (const PoseGraphEdge& e : edges) {
    RSSLAM_CHECK_MSG(S_w_kf->count(e.from) && S_w_kf->count(e.to),
                     "edge " << e.from << "->" << e.to << " names a missing vertex");
    if (!movable.count(e.from) && !movable.count(e.to)) continue;
    problem.AddResidualBlock(NewEdgeCost(e), new ceres::HuberLoss(options.huber_delta),
                             block(e.from), block(e.to));
  }
  if (params.empty()) return summary;
  bool held = false;
  for (auto& [id, p] : params) {
    problem.SetManifold(p.data(), new Sim3Manifold);
    if (!movable.count(id)) {
      problem.SetParameterBlockConstant(p.data());
      held = true;
    }
  }
  if (!held) problem.SetParameterBlockConstant(params.begin()->second.data());  // the gauge

  summary = Solve(options, &problem);
  if (summary.usable) {
    for (auto& [id, p] : params) (*S_w_kf)[id] = Sim3FromParams(p.data());
  }
  return summary;
}

}  // namespace rsslam::optim

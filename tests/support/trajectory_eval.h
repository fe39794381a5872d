// Trajectory measures the end-to-end tests share: path length and ATE after Sim(3) alignment
// with pairs associated by time, as `rsslam eval` computes them by default.
#pragma once

#include <string>

#include "rsslam/eval/evaluate.h"
#include "rsslam/geometry/trajectory.h"

namespace rsslam::testing {

inline double PathLengthM(const Trajectory& t) {
  double l = 0;
  for (size_t i = 1; i < t.size(); ++i)
    l += (t[i].T_w_c.translation() - t[i - 1].T_w_c.translation()).norm();
  return l;
}

// An evaluation input whose frame indices are the pose indices.
inline eval::TrajectoryInput EvalInput(const std::string& name, const Trajectory& poses) {
  eval::TrajectoryInput in{name, poses, {}, true};
  for (size_t i = 0; i < poses.size(); ++i) in.frame_index.push_back(static_cast<long long>(i));
  return in;
}

// ATE (and alignment) of `est` against `gt`, Sim(3) alignment, no RPE.
inline eval::EvalResult AteByTime(const Trajectory& gt, const Trajectory& est) {
  eval::EvalOptions opt;
  opt.compute_rpe = false;
  return eval::Evaluate(EvalInput("gt", gt), EvalInput("est", est), opt);
}

}  // namespace rsslam::testing

// Pairing reference and estimated poses: by time stamp (the TUM benchmark's associate.py) or by
// frame index (the thesis compares the keyframe indices of two runs, §3.2 "Data extraction").
#pragma once

#include <cstddef>
#include <vector>

namespace rsslam::eval {

struct Match {
  size_t ref = 0;  // index into the reference trajectory
  size_t est = 0;  // index into the estimated trajectory
};

struct TimeAssociationOptions {
  double max_dt_s = 0.02;  // associate.py's --max_difference default
  double offset_s = 0.0;   // added to the estimate's stamps (associate.py --offset)
  void Check() const;
};

// associate.py semantics: every pair with |t_ref - (t_est + offset)| < max_dt is a candidate;
// candidates are taken smallest difference first, each pose at most once. Sorted by `ref`.
// Both stamp lists must be strictly increasing.
std::vector<Match> AssociateByTime(const std::vector<double>& t_ref,
                                   const std::vector<double>& t_est,
                                   const TimeAssociationOptions& options);

// Pairs with equal frame index; both lists strictly increasing. Sorted by `ref`.
std::vector<Match> AssociateByIndex(const std::vector<long long>& ref,
                                    const std::vector<long long>& est);

}  // namespace rsslam::eval

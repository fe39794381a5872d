#include "rsslam/eval/association.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "rsslam/util/error.h"

namespace rsslam::eval {

void TimeAssociationOptions::Check() const {
  if (!(max_dt_s > 0.0) || !std::isfinite(max_dt_s)) {
    throw InputError(
        "", 0, "expected a positive maximum time difference, found " + std::to_string(max_dt_s));
  }
  if (!std::isfinite(offset_s)) throw InputError("", 0, "expected a finite time offset");
}

std::vector<Match> AssociateByTime(const std::vector<double>& t_ref,
                                   const std::vector<double>& t_est,
                                   const TimeAssociationOptions& options) {
  options.Check();
  // Candidates (|Δt|, ref, est): both lists are sorted, so each reference stamp only needs the
  // window of estimate stamps within max_dt of it, not all n·m pairs as associate.py builds.
  std::vector<std::tuple<double, size_t, size_t>> candidates;
  size_t lo = 0;
  for (size_t i = 0; i < t_ref.size(); ++i) {
    while (lo < t_est.size() && t_est[lo] + options.offset_s <= t_ref[i] - options.max_dt_s) ++lo;
    for (size_t j = lo; j < t_est.size(); ++j) {
      const double d = t_ref[i] - (t_est[j] + options.offset_s);
      if (-d >= options.max_dt_s) break;
      if (std::abs(d) < options.max_dt_s) candidates.emplace_back(std::abs(d), i, j);
    }
  }
  // Ties broken by (ref, est), as Python's tuple sort does.
  std::sort(candidates.begin(), candidates.end());
  std::vector<char> ref_used(t_ref.size(), 0), est_used(t_est.size(), 0);
  std::vector<Match> matches;
  for (const auto& [d, i, j] : candidates) {
    if (ref_used[i] || est_used[j]) continue;
    ref_used[i] = est_used[j] = 1;
    matches.push_back({i, j});
  }
  std::sort(matches.begin(), matches.end(),
            [](const Match& a, const Match& b) { return a.ref < b.ref; });
  return matches;
}

std::vector<Match> AssociateByIndex(const std::vector<long long>& ref,
                                    const std::vector<long long>& est) {
  std::vector<Match> matches;
  size_t j = 0;
  for (size_t i = 0; i < ref.size(); ++i) {
    while (j < est.size() && est[j] < ref[i]) ++j;
    if (j < est.size() && est[j] == ref[i]) matches.push_back({i, j});
  }
  return matches;
}

}  // namespace rsslam::eval

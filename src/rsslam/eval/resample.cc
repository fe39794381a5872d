#include "rsslam/eval/resample.h"

#include <algorithm>

#include "rsslam/eval/pchip.h"
#include "rsslam/util/error.h"

namespace rsslam::eval {

ResampledTrajectory ResampleAt(const std::vector<double>& est_keys, const Trajectory& est,
                               const std::vector<double>& query_keys) {
  RSSLAM_CHECK(est_keys.size() == est.size() && est.size() >= 2);
  std::vector<double> coord[3];
  for (int c = 0; c < 3; ++c) {
    coord[c].reserve(est.size());
    for (const StampedPose& p : est) coord[c].push_back(p.T_w_c.translation()[c]);
  }
  const Pchip px(est_keys, coord[0]), py(est_keys, coord[1]), pz(est_keys, coord[2]);

  ResampledTrajectory out;
  for (size_t q = 0; q < query_keys.size(); ++q) {
    const double key = query_keys[q];
    if (!px.Covers(key)) {
      ++out.dropped;
      continue;
    }
    size_t k = static_cast<size_t>(std::upper_bound(est_keys.begin(), est_keys.end(), key) -
                                   est_keys.begin());
    k = std::min(k == 0 ? 0 : k - 1, est_keys.size() - 2);
    const double s = (key - est_keys[k]) / (est_keys[k + 1] - est_keys[k]);
    const SO3 R = Slerp(est[k].T_w_c.so3(), est[k + 1].T_w_c.so3(), s);
    out.query.push_back(q);
    out.T_w_c.emplace_back(R, Vec3(px(key), py(key), pz(key)));
  }
  return out;
}

}  // namespace rsslam::eval

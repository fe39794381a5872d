#include "rsslam/eval/rpe.h"

#include <algorithm>
#include <cmath>

#include "rsslam/util/error.h"

namespace rsslam::eval {

void RpeOptions::Check() const {
  if (!(delta > 0.0) || !std::isfinite(delta)) {
    throw InputError("", 0, "expected a positive RPE delta, found " + std::to_string(delta));
  }
  if (unit == DeltaUnit::kFrames && delta != std::floor(delta)) {
    throw InputError(
        "", 0,
        "expected a whole number of frames for the RPE delta, found " + std::to_string(delta));
  }
  if (!(scale > 0.0) || !std::isfinite(scale) || !std::isfinite(offset_s)) {
    throw InputError("", 0, "expected a positive finite RPE scale and a finite offset");
  }
}

size_t FindClosestIndex(const std::vector<double>& v, double t) {
  RSSLAM_CHECK(!v.empty());
  size_t begin = 0, end = v.size(), best = 0;
  double diff = std::abs(v[0] - t);
  while (begin < end) {
    const size_t mid = (begin + end) / 2;
    if (std::abs(v[mid] - t) < diff) {
      diff = std::abs(v[mid] - t);
      best = mid;
    }
    if (v[mid] == t) return mid;
    if (v[mid] > t) {
      end = mid;
    } else {
      begin = mid + 1;
    }
  }
  return best;
}

RpeResult ComputeRpe(const std::vector<double>& ref_keys, const Trajectory& ref,
                     const std::vector<double>& est_keys, const Trajectory& est,
                     const RpeOptions& options) {
  options.Check();
  RSSLAM_CHECK(ref_keys.size() == ref.size() && est_keys.size() == est.size());
  RpeResult result;
  if (ref.size() < 2 || est.size() < 2) {
    result.trans_m = result.rot_deg = ComputeErrorStats({});
    return result;
  }
  // The abscissa delta is measured on: stamps, or positions in the file.
  std::vector<double> est_axis = est_keys;
  if (options.unit == DeltaUnit::kFrames) {
    for (size_t i = 0; i < est_axis.size(); ++i) est_axis[i] = static_cast<double>(i);
  }
  double max_diff = options.max_ref_key_diff;
  if (max_diff < 0.0) {
    std::vector<double> spacing;
    for (size_t k = 0; k + 1 < ref_keys.size(); ++k)
      spacing.push_back(ref_keys[k + 1] - ref_keys[k]);
    max_diff = 2.0 * ComputeErrorStats(spacing).median;
  }
  auto matched_ref = [&](size_t i, size_t* r) {
    const double key = est_keys[i] + options.offset_s;
    *r = FindClosestIndex(ref_keys, key);
    return !(std::abs(ref_keys[*r] - key) > max_diff);
  };
  std::vector<double> trans, rot_deg;
  for (size_t i = 0; i < est.size(); ++i) {
    const size_t j = FindClosestIndex(est_axis, est_axis[i] + options.delta);
    if (j == est.size() - 1) continue;
    size_t r0 = 0, r1 = 0;
    if (!matched_ref(i, &r0) || !matched_ref(j, &r1)) continue;
    SE3 d_est = est[j].T_w_c.Inverse() * est[i].T_w_c;
    d_est.translation() *= options.scale;
    const SE3 d_ref = ref[r1].T_w_c.Inverse() * ref[r0].T_w_c;
    const SE3 error = d_est.Inverse() * d_ref;
    RpePair p{i, j, r0, r1, error.translation().norm(), error.so3().Log().norm()};
    result.pairs.push_back(p);
    trans.push_back(p.trans_m);
    rot_deg.push_back(p.rot_rad * 180.0 / M_PI);
  }
  result.trans_m = ComputeErrorStats(trans);
  result.rot_deg = ComputeErrorStats(rot_deg);
  return result;
}

}  // namespace rsslam::eval

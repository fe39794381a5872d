#include "rsslam/tracking/tracking_recovery.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "rsslam/util/error.h"

namespace rsslam {

void RecoveryOptions::Check() const { CheckOptionRanges(*this, "recovery."); }

std::vector<SE3> AlternativeGuesses(const SE3& T_kf_f_predicted, const SE3& T_kf_f_previous,
                                    const RecoveryOptions& options) {
  options.Check();
  std::vector<SE3> guesses;
  guesses.push_back(T_kf_f_predicted);
  const SE3 motion = T_kf_f_previous.Inverse() * T_kf_f_predicted;  // previous → predicted
  const Vec6 xi = motion.Log();
  guesses.push_back(T_kf_f_previous * SE3::Exp(0.5 * xi));  // half velocity
  guesses.push_back(T_kf_f_previous);                       // no motion
  guesses.push_back(T_kf_f_previous * SE3::Exp(2.0 * xi));  // double velocity
  // Small rotations of the prediction about its own centre, 26 directions of the unit cube.
  for (int ring = 1; ring <= options.rotation_rings; ++ring) {
    const double angle = ring * options.rotation_step_deg * M_PI / 180.0;
    for (int ix = -1; ix <= 1; ++ix) {
      for (int iy = -1; iy <= 1; ++iy) {
        for (int iz = -1; iz <= 1; ++iz) {
          if (ix == 0 && iy == 0 && iz == 0) continue;
          const Vec3 axis = Vec3(ix, iy, iz).normalized();
          guesses.push_back(T_kf_f_predicted * SE3(SO3::Exp(angle * axis), Vec3::Zero()));
        }
      }
    }
  }
  return guesses;
}

RecoveryOutcome TrackWithRecovery(SE3Tracker& tracker, const TrackingReference& reference,
                                  const TrackingFrame& frame, const SE3& T_kf_f_predicted,
                                  const SE3& T_kf_f_previous, const AffineBrightness& affine,
                                  const RecoveryOptions& options) {
  RecoveryOutcome out;
  out.result = tracker.Track(reference, frame, T_kf_f_predicted, affine);
  out.full_tracks = 1;
  if (!out.result.lost) return out;

  const std::vector<SE3> guesses = AlternativeGuesses(T_kf_f_predicted, T_kf_f_previous, options);
  SE3Tracker::Options quick_options = tracker.options();
  LmSchedule& quick = quick_options.schedule;
  quick.finest_level = std::max(quick.finest_level, quick.coarsest_level - options.coarse_levels + 1);
  SE3Tracker quick_tracker(quick_options);
  std::vector<double> cost(guesses.size(), INFINITY);
  for (size_t i = 1; i < guesses.size(); ++i) {
    const SE3TrackingResult r = quick_tracker.Track(reference, frame, guesses[i], affine);
    if (r.loss != TrackingLoss::kDiverged) cost[i] = r.final_cost;
  }
  std::vector<size_t> order(guesses.size() - 1);
  std::iota(order.begin(), order.end(), 1);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return cost[a] < cost[b]; });
  for (size_t k = 0; k < order.size() && k < static_cast<size_t>(options.max_full_tracks); ++k) {
    const size_t i = order[k];
    if (!std::isfinite(cost[i])) break;
    SE3TrackingResult r = tracker.Track(reference, frame, guesses[i], affine);
    ++out.full_tracks;
    const bool better_lost = out.result.lost && r.final_cost < out.result.final_cost;
    if (!r.lost || better_lost) {
      out.result = std::move(r);
      out.guess_index = static_cast<int>(i);
    }
    if (!out.result.lost) break;
  }
  return out;
}

}  // namespace rsslam

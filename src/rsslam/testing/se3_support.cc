#include "rsslam/testing/se3_support.h"

#include <cstdio>

#include "rsslam/tracking/se3_tracker.h"

namespace rsslam::testing {

int BasinRun(int num_perturbations, int* wrong_but_tracked) {
  *wrong_but_tracked = 0;
  const Keyframe& kf = SharedKeyframe();
  const SE3 T_kf_f_true(SO3::Exp(Vec3(0.02, -0.04, 0.03)), Vec3(0.04, -0.02, 0.03));
  const TrackingFrame frame = RenderFrame(kf, T_kf_f_true);
  std::mt19937 rng(5);
  SE3Tracker tracker;
  int converged = 0;
  for (int i = 0; i < num_perturbations; ++i) {
    const SE3 guess = T_kf_f_true * RandomMotion(&rng, 0.0, 0.05, 0.0, 5 * kDeg);
    const SE3TrackingResult r = tracker.Track(kf.ref, frame, guess);
    const bool ok = TranslationError(r.T_kf_f, T_kf_f_true) < 2e-3 &&
                    RotationErrorDeg(r.T_kf_f, T_kf_f_true) < 0.1;
    converged += ok ? 1 : 0;
    if (!ok && !r.lost) ++*wrong_but_tracked;
  }
  std::printf("basin: %d of %d perturbations converged\n", converged, num_perturbations);
  return converged;
}

}  // namespace rsslam::testing

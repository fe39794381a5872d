// The Options tree of the whole system: every tunable, with its commented default, in one nested
// struct that apps/ fills from flags and files and writes into summary.json.
#pragma once

#include <cstdint>
#include <string>

#include "rsslam/camera/pinhole.h"
#include "rsslam/camera/rolling_shutter.h"
#include "rsslam/depth/options.h"
#include "rsslam/loop/constraints.h"
#include "rsslam/optim/pose_graph.h"
#include "rsslam/rs/depth_grid.h"
#include "rsslam/rs/rectifier.h"
#include "rsslam/tracking/se3_tracker.h"
#include "rsslam/tracking/tracking_recovery.h"
#include "rsslam/tracking/tracking_reference.h"

namespace rsslam::system {

enum class RollingShutterMode {
  kOff,              // treat every frame as global shutter (plain LSD-SLAM)
  kRectifyRotation,  // rectify rows with the rotation-only model (eq. 3.2)
  kRectify,          // rectify rows with rotation + plane-induced translation (eq. 3.5)
  // Track the raw frame with the rolling-shutter-aware tracker (first-row pose and velocity,
  // tracking/rs_se3_tracker.h), then rectify it with that pose and velocity (eq. 3.5) for new
  // keyframes; the depth update searches the raw frame with that motion (aware_depth).
  kAware,
};
const char* ToString(RollingShutterMode mode);
RollingShutterMode ParseRollingShutterMode(const std::string& s);  // InputError if unknown

enum class RsMotionSource {
  kKeyframe,  // thesis: interpolate from identity at the keyframe to the prediction at t_f
  kVelocity,  // interpolate between the previous tracked frame and the prediction at t_f
};
const char* ToString(RsMotionSource source);
RsMotionSource ParseRsMotionSource(const std::string& s);

// The depth the translation model (kRectify) rectifies with (rs/rectifier.h).
enum class RsTranslationDepth {
  kPlane,     // eq. 3.5: one fronto-parallel plane at rectifier.plane_depth (keyframe units)
  kKeyframe,  // per grid node: the current keyframe's depth moved into the frame (rs/depth_grid.h)
};
const char* ToString(RsTranslationDepth depth);
RsTranslationDepth ParseRsTranslationDepth(const std::string& s);  // "plane" | "keyframe"

// What aware mode's depth update searches in (new keyframes: RsAwareKeyframe).
enum class RsAwareDepth {
  kRectified,  // the frame rectified with the tracked motion and one plane depth (eq. 3.5)
  kRows,       // the raw frame, each pixel with the pose of its match's row (depth/row_stereo.h)
};
const char* ToString(RsAwareDepth depth);
RsAwareDepth ParseRsAwareDepth(const std::string& s);  // "rectified" | "rows"

// What image and geometry aware mode's new keyframes have.
enum class RsAwareKeyframe {
  kRectified,  // the frame rectified with the tracked motion (a global-shutter view at t_f)
  // The raw frame with its tracked velocity: each pixel and its inverse depth belong to the
  // camera of its row (map/keyframe_rows.h; Kim, Cadena & Reid 2016).
  kRaw,
};
const char* ToString(RsAwareKeyframe keyframe);
RsAwareKeyframe ParseRsAwareKeyframe(const std::string& s);  // "rectified" | "raw"

struct RollingShutterOptions {
  RollingShutterMode mode = RollingShutterMode::kOff;
  // Measured before the initial-validity fix of the random depth (9401cf7, which changes every
  // end-to-end number; ATE RMSE m after Sim(3) alignment / frames lost; single runs,
  // run seed 0, synchronous; `rsslam simulate --preset P --frames N --seed S`, then `rsslam run
  // --rolling-shutter M` on rs/ and off on gs/):
  //   fast 150 seed 5:  off 0.399/17, rectify 0.409/0, GS 0.0122/0; true motion (SetKnownMotion,
  //                     plane 2 m) 0.138/0, plane 3 m 0.209/0, plane 1.2 m 0.191/113 (with an early
  //                     zero-gradient-only suppress_invalid),
  //                     rotation only 0.071/0.
  //   fast 150 seed 6:  off 0.187/0, rectify 0.047/0, GS 0.0120/0.
  //   medium 240 seed 1: off 0.191/0, rectify (with suppress_invalid) 0.154/1.
  // After 9401cf7: fast seed 5 off 0.259/75, rectify 0.228/108; fast seed 6 rectify 0.049/0.
  // The fast target (rectify ≤ ½ off, no more lost, ≤ 1.5× GS) holds on seed 6 but for
  // the last (3.9× GS); on seed 5 not even with the true motion. With the true motion the
  // plane-induced translation (eq. 3.5) is the limit: on the fast preset the camera moves
  // ~3 cm during the readout, a shift of 15 px / Z[m] at f = 500, and one plane depth for the
  // whole image leaves several pixels for the room's 1–4 m (rs/rectifier_sim_test.cc: RMS to
  // GS 3.5 grey levels with the median depth as plane, 5–7.5 with 2 m, 9–19 with 1.2 m, 6–17
  // rotation only, vs 2 for pure resampling). The per-pixel depth (translation_depth below)
  // removes it with the exact depth but not end to end with the keyframe's. Current main (the
  // velocity window of 0.11 s): fast seed 5 GS 0.0025/0, off 0.259/75, rectify 0.206/1, true
  // motion 0.081/0 (plane 2 m: 0.100/0 on this build); fast seed 6 off 0.187/0, rectify
  // 0.101/0 (0.049 before the window change).
  // Earlier (before the bootstrap keyframe changes; keyframe source / velocity source / off):
  // slow 240 seed 1: 0.161 / 0.037 / 0.068 m; medium 240 seed 1: 0.325 / 0.127 / 0.188 m;
  // fast 150 seed 5: 0.397 / 0.319 / 0.394 m. The thesis' keyframe source extrapolates the mean
  // motion since the keyframe across the readout, which hand-held motion does not follow. (Its
  // images after the bootstrap were closer to global shutter on the medium preset: 45 % vs 80 %
  // of the raw distance, tests/rectify/system_rectify_test.cc.)
  RsMotionSource motion = RsMotionSource::kVelocity;
  // Rectify → track, then rectify again with the tracked pose and re-track this many extra times
  // (0 = rectify once with the prediction, the thesis' scheme). Measured (rectify, plane, run
  // seed 0, ATE m / lost; 1 vs 0): fast 150 seed 5 0.206/1 vs 0.383/1; fast 150 seed 6 0.101/0
  // vs 0.116/0; slow 150 seed 1 0.0072/0 vs 0.0072/0; medium 240 seed 1 0.156/1 vs 0.154/1.
  // On real data the opposite: TUM fr3_teddy (first 200, off 0.0510/0), rectify-rotation at a
  // readout of 15 ms 0.2245/0 with the extra pass vs 0.068/0 without. Kept at 1 for the
  // simulator. Teddy rectify at 15 ms is bimodal across run seeds (with the AVX2 tracker: seeds
  // 0–3 0.153 / 0.064 / 0.064 / 0.277 with the pass; seeds 1–3 0.287 / 0.259 / 0.070 (38 lost)
  // without; off 0.050 / 0.036 / 0.051 / 0.045), so single teddy runs do not rank these
  // variants. Keeping the re-tracked pose only when its final cost is lower was tried and not kept:
  // teddy rectify 15 ms seeds 0–3 0.239 / 0.062 / 0.074 / 0.060, fast 150 seed 5 0.230/1 (0.219/1
  // always), seed 6 0.116/0 (0.101/0), slow 150 seed 1 0.0070 (0.0068), medium 240 seed 1 0.1535/1
  // (0.1537/1); it rejected a third of the passes.
  int extra_iterations = 1;
  // The extra passes re-track from the tracked pose on pyramid levels extra_pass_coarsest_level
  // .. finest only (-1: the tracking's full coarse-to-fine range). A full re-track from a pose
  // that has already converged need not come back to it: the coarse levels pull it away and
  // level 0's few iterations do not undo that. On exact images this matters (fast 150 seed 5,
  // run seed 0, ATE m): the GS images through the rectify path with an identity warp give
  // 0.0469 with a full re-track, 0.0027 from level 2 (0.0026 without the pass). With the
  // predicted motion it does not (full / from level 2 / from level 1): fast seed 5 0.217/1 /
  // 0.211/1 / 0.284/1, seed 6 0.101 / 0.103 / 0.103, slow 150 seed 1 0.0067 / 0.0069 / 0.0068,
  // medium 240 seed 1 0.149/1 / 0.146/1 / 0.151/1; teddy rectify 15 ms run seeds 0–3 0.153 /
  // 0.064 / 0.064 / 0.277 full, 0.257 / 0.069 / 0.266 / 0.130 (1 lost) from level 2. So the
  // default stays the full range; level 2 is for runs with known motion.
  int extra_pass_coarsest_level = -1;
  // Rectify while the random initial depth is still converging (the first bootstrap_frames)?
  // Then the predicted intra-frame motion comes from poses tracked against random depth, and
  // bending the images with it hurts more than the rolling shutter (slow preset, velocity
  // source: ATE 0.099 vs 0.027 m on 60 frames, 0.228 vs 0.040 m on 240 frames).
  bool rectify_during_bootstrap = false;
  // When rectification starts (after the bootstrap) and the current keyframe's image is the raw
  // RS image, make the first rectified frame a keyframe (System::Feed).
  bool new_keyframe_when_rectification_starts = true;
  // Velocity source: the velocity is taken from the oldest tracked frame at most this long
  // before the current one. The poses of rectified frames depend on the velocity used to
  // rectify them, so a one-frame velocity closes a feedback loop (System::Rectify); a window of
  // three frames (at 30 Hz) damps it. Measured with the initial validity of 20 (run seed 0,
  // ATE m / lost; window 0.04 → 0.11 s): slow 150 seed 1 rectify 0.0088/0 → 0.0072/0,
  // rectify-rotation 0.195/9 → 0.018/0 (the one-frame loop diverged within five frames of the
  // bootstrap's end); fast 150 seed 5 rectify 0.228/108 → 0.206/1 (off 0.259/75), rotation
  // 0.040/120 → 0.053/117; medium 240 seed 1 rectify 0.149/1 → 0.156/1 (off 0.218/0). Four
  // frames (0.134 s): fast rectify 0.40/1, rotation 0.163/1. During the bootstrap the poses
  // come from the random depth and four frames are used.
  double velocity_window_s = 0.11;
  double bootstrap_velocity_window_s = 0.134;
  // The extra passes' rectification (System::Rectify with the tracked pose) anchors the velocity
  // at the oldest tracked frame at most this long before the frame (as velocity_window_s).
  // Error of the rotation rate over the readout against the simulator's 1 kHz ground truth (RMS
  // over the frames after the bootstrap, rad/s; run seed 0, default rectify run; true |ω| RMS
  // 1.47 on fast 150 seed 5, 1.16 on seed 6), from the system's tracked poses of frames k−a..k+b:
  // seed 5: predicted (window, predicted pose) 0.357, extra pass 0.275, k−2..k 0.255, k−1..k
  // 0.283, k−1..k+1 0.193, k..k+1 0.149; seed 6: 0.229, 0.190, 0.155, 0.124, 0.089, 0.105. (From
  // the true frame poses: k..k+1 0.005, k−1..k+1 0.045, k−1..k 0.094: with t_r = 0.03 s at 30 Hz
  // the readout's middle is close to the middle of k..k+1.) The velocity (|v| RMS 1.04 / 1.07
  // m/s, one Sim(3) scale for the run): seed 5 0.91 / 0.66 / 0.52 for predicted / extra pass /
  // k..k+1, seed 6 0.33 / 0.32 / 0.33. A shorter window follows the rate better but does not
  // rank end to end (ATE m / lost, run seed 0; 0.04 / 0.07 / 0.11 s): fast seed 5 0.402/3 /
  // 0.298/1 / 0.2165/1, seed 6 0.044/0 / 0.079/0 / 0.101/0, slow 150 seed 1 0.0107/0 (0.04) vs
  // 0.0067/0, medium 240 seed 1 0.151/1 vs 0.149/1; TUM fr3_teddy rectify 15 ms, run seeds 0–3,
  // 0.056 / 0.264 / 0.050 / 0.228 vs 0.153 / 0.064 / 0.064 / 0.277 (bimodal as before). Kept at
  // the window of the prediction.
  double extra_pass_velocity_window_s = 0.11;
  // Rectify each depth update's frame again once the next frame is tracked, with the motion
  // between the two tracked poses (k..k+1, the closest of the estimates above) instead of the
  // window's, and refine the keyframe's depth with that image (System::Feed). The update of
  // frame k then waits for frame k+1's tracking, so frame k+1 tracks against depth one update
  // older (as the threaded runner may). New keyframes are not delayed. Its images are closer to
  // global shutter (tests/rectify/system_rectify_test.cc: 2.2 vs 3.9 grey levels RMS on the
  // medium preset; fast seed 5: rotation-rate error 0.230 vs the extra pass' 0.341 rad/s in the
  // same run), but end to end it is worse everywhere (ATE m / lost, run seed 0, on vs off):
  // fast 150 seed 5 0.284/1 vs 0.2165/1, seed 6 0.327/0 vs 0.101/0, slow 150 seed 1 0.0153/0 vs
  // 0.0067/0, medium 240 seed 1 0.211/1 vs 0.149/1. The one-update lag alone (held, not rectified
  // again) is neutral: fast seed 5 0.200/1, seed 6 0.102/0. A likely cause, not verified: the
  // keyframe's image and the tracked frames keep the window's (lagging) rectification, and depth
  // from differently rectified images disagrees with it. Re-tracking the image rectified again
  // from its tracked pose and keeping that pose for the depth update and the written trajectory
  // was tried and not kept: fast seed 5 0.240/68, seed 6 0.153/0 (extra passes' levels from 2:
  // 0.366/1, 0.128/0). Off by default.
  bool delayed_depth_rectification = false;
  // Keep the rectified pixels whose source lies outside the RS image (border fill) out of
  // tracking and depth (rs/invalid_region.h): zero gradient there and invalid_margin_px (at each
  // pyramid level) around it, so no depth candidate, random depth or hole filling starts there;
  // no keyframe depth there; tracking sees it as non-finite intensity and drops such points as
  // outside the image. Off by default: neutral on the predicted motion and not better
  // everywhere with the true one. Measured (ATE m / frames lost of 150, run seed 0, sync; on vs
  // off): fast sim seed 5, velocity source 0.413/0 vs 0.409/0; fast seed 6 0.047/0 vs 0.047/0;
  // fast seed 5 true motion, plane 3 m 0.125/0 vs 0.209/0. (A first version with the zero
  // gradient only, no dropping, lost 100 frames on fast seed 5 as "too few good residuals".)
  // The test tests/rectify/system_rectify_test.cc checks the keyframe side.
  bool suppress_invalid = false;
  int invalid_margin_px = 2;
  // kRectify: the depth of each rectified pixel's point. kKeyframe moves the current keyframe's
  // semi-dense inverse depth (its confident estimates, depth_grid.max_idepth_var) into the frame
  // with the pose the frame is rectified at (predicted, then tracked in the extra passes) and
  // gives every node of the rectifier's grid its own depth; where the keyframe has too little
  // depth the plane is used. With the true motion and the exact depth it removes the plane's
  // error (rs/rectifier_sim_test.cc, fast preset: RMS to GS 2.85 / 1.95 / 2.12 / 1.45 grey
  // levels vs 4.68 / 3.18 / 2.12 / 1.88 with the median-depth plane), and with the system's own
  // depth and the true motion on fast seed 5 the processed frames came to 3.9–4.5 vs 6–7 with
  // the plane while the keyframe's depth was good, but worse (up to 13 vs 9) after keyframes
  // whose depth was not. End to end it did not beat the plane, so the plane stays the default.
  // Measured (run seed 0, sync, 150 frames, ATE m / lost; plane vs keyframe; the per-pixel
  // runs with max_idepth_var 0.001 unless said): fast seed 5 predicted motion 0.206/1 vs
  // 0.268/1 (0.413/1 with every valid estimate); fast seed 6 0.101/0 vs 0.105/0 (0.204/0 with
  // every estimate); fast seed 5 true motion (plane 2 m; with every estimate) 0.100/0 vs
  // 0.365/56. A suspected cause, not verified: the keyframe depth's scale drifts while it is
  // refined (mean inverse depth 1.0 → 1.8 within one keyframe on fast seed 5), and unconfirmed
  // estimates remain valid; the plane only needs the mean. Not the scale forced by the known-
  // motion experiments (the keyframe's mean depth at --rs-plane-depth): with the keyframe's depth
  // scaled by the known over the tracked baseline from the keyframe (once over 3 cm) instead,
  // fast seed 5 true motion gave 0.384/0 (forced mean 0.366/0; with no extra pass and bicubic
  // sampling 0.365/0 vs the plane's 0.101/0; exact depth 0.066).
  RsTranslationDepth translation_depth = RsTranslationDepth::kPlane;
  // Relocalisation tracks a lost frame against (rectified) keyframes: rectify it first with the
  // rotation rate of the last tracked frames (rotation only: the frame's pose and depth are not
  // known yet; with SetKnownMotion, the known motion)? Measured (ATE m / lost of 150, fast seed
  // 5, raw vs rectified): rectify 0.206/1 vs 0.393/2; rectify-rotation 0.053/117 vs 0.229/4
  // (it relocalises where the raw frame does not, but onto a worse trajectory). Off by default.
  bool rectify_relocalisation = false;
  rs::DepthGridOptions depth_grid;
  // Aware mode: the constant-velocity prior of the aware tracker towards a fixed prediction
  // (RsSE3Tracker::Options::velocity_prior_*, ½ (ν − ν_pred)ᵀ W (ν − ν_pred) in the units of the
  // summed normalised Huber cost; ν_pred the velocity from the velocity window's anchor to the
  // predicted pose), and the prior coupled to the pose (motion_prior_*: ν against the motion
  // from the anchor frame, the oldest tracked frame at most aware_motion_window_s before this
  // one, else the last one, to the pose being estimated). With estimated depth the velocity of
  // one frame's 30 ms readout is weakly observable and trades off against the pose: with the
  // fixed prior at 1e4 alone (the former default) the tracked angular velocity was 24°/s off the
  // truth (median) on slow 150 seed 1 where the truth is 15°/s and the prediction 2°/s off, and
  // the translational velocity pointed away from the truth (median cosine −0.70); each keyframe,
  // rectified with that velocity, passed the error on. Tied to the pose, it is 2.1°/s off
  // (cosine 0.998). The fixed prior is off by default: it does not pull the pose.
  // Measured (ATE m / frames lost, run seed 0, sync, 640×480; the former defaults = fixed 1e4,
  // no motion prior, plane; "kf" = aware_translation_depth keyframe; fixed prior 0 unless said):
  //   slow 150 s1:  former 0.0453/0; fixed 1e6 0.0165; motion 1e4 (last frame) 0.0404, 1e6 0.0180,
  //     1e8 0.0160; motion 1e8 window 0.11 0.0133; kf + motion 1e6 / 1e8 window 0.11 0.0112 /
  //     0.0099, + fixed 1e4 0.0115 (rectify 0.0067, GS off 0.0056)
  //   fast 150 s5:  former 0.3041/56; kf + motion 1e6 window 0.11 0.4027/0, window 0.07 0.2855/55,
  //     window 0 0.3224/83; motion 1e5 0.4003/0; plane 0.3944/0; + fixed 1e4 0.3604/0
  //     (rectify 0.2165/1, RS off 0.4121/0, GS off 0.0026)
  //   fast 150 s6:  former 0.1065/0; motion 1e6 window 0 0.1936, window 0.11 0.2335 (plane);
  //     kf + motion 1e6 window 0.11 0.1018/0, 1e8 0.1308, + fixed 1e4 0.1186 (rectify 0.1012)
  //   medium 240 s1: former 0.1453/0; kf + motion 1e6 window 0.11 0.1330/0
  //   TUM fr3 teddy (first 200) with --readout 0.02: former 0.4189/85, these 0.2078/1 (without
  //     a readout the frames are global shutter and aware mode is idle: 0.0499 either way).
  // On the fast preset the motion over the window lags the bursts (angular velocity 14°/s off
  // at median on seed 5, as much as the prediction), so aware mode stays behind rectify there.
  double aware_prior_weight_v = 0.0;         // per (keyframe unit / s)²
  double aware_prior_weight_w = 0.0;         // per (rad / s)²
  double aware_motion_prior_weight_v = 1e6;  // per (keyframe unit / s)²
  double aware_motion_prior_weight_w = 1e6;  // per (rad / s)²
  double aware_motion_window_s = 0.11;       // 0: the last tracked frame
  // Aware mode: the motion prior's target follows the acceleration
  // (RsSE3Tracker::Options::motion_prior_trend, its gain; 0: off): extrapolated to the middle of
  // the readout from the mean velocities since the anchor frame and over the interval before it,
  // from the oldest tracked frame at most aware_motion_trend_window_s before the anchor to the
  // anchor; not after a gap in the tracked frames (either anchor outside its window).
  // Aware mode: Huber thresholds of the motion prior (RsSE3Tracker::Options::motion_prior_huber_*;
  // 0: quadratic).
  // With exact poses (the ground truth's) the target's angular velocity is off the readout's
  // mean (median / 90th percentile over the frames, scripts/velocity_error.py --anchor 0.1):
  // fast 150 s5 5.3 / 22.4°/s since the anchor, 1.9 / 8.6 with the trend; slow 150 s1 1.7 / 3.1
  // → 0.2 / 0.4. Measured in the system (ATE m / frames lost, run seeds 0, 1, 2 on fast 150 s5,
  // fast 150 s6, slow 150 s1, seed 0 on medium 240 s1 and on TUM fr3 teddy (first 200) with
  // --readout 0.015, 0.020, 0.033; in brackets the tracked angular velocity's median error in
  // °/s against the dense ground truth, from frames.csv):
  //   defaults:        s5 0.3600/0 (12.4), 0.2673/1 (14.0), 0.2689/0 (13.8); s6 0.0710 (8.6),
  //     0.0714 (8.6), 0.0773 (8.8); slow 0.0088 (2.6), 0.0099 (2.9), 0.0086 (2.5); medium
  //     0.1388 (5.2); teddy 0.2465, 0.0525, 0.0539 (no frame lost)
  //   trend 1:         s5 0.2626 (9.4), 0.2477 (8.9), 0.3187 (10.7); s6 0.0566 (6.6), 0.0610
  //     (6.7), 0.0624 (6.1); slow 0.0085 (2.4), 0.0087 (2.7), 0.0079 (2.2); medium 0.1431 (2.7);
  //     teddy 0.3077/1, 0.2688/4, 0.0668 (the same with and without the gap rule)
  //   trend 0.5:       s5 0.3353 (14.5), 0.3281 (14.4), 0.3233 (10.8); s6 0.0527, 0.0529,
  //     0.0655; slow 0.0081, 0.0089, 0.0082; medium 0.1418; teddy 0.1254/3, 0.0836, 0.0795
  //   trend 1, window 0.07: s5 0.2608 (11.2), 0.2658 (9.8), 0.3599 (14.2); s6 0.0478 (5.1),
  //     0.0463 (4.7), 0.0549 (5.3); slow 0.0085, 0.0080, 0.0078 (1.9–2.4); medium 0.1505 (2.5);
  //     teddy 0.2529, 0.0713, 0.0706
  //   trend 1, trend window 0.2: s5 0.2701 (10.3), 0.3141 (13.0), 0.2202 (13.1); s6 0.0680,
  //     0.0701, 0.0645; slow 0.0079, 0.0084, 0.0079; medium 0.1413 (2.5); teddy 0.2054/1,
  //     0.2872, 0.0639
  //   Huber ω 0.035 rad/s (2°/s), v 0.05: s5 0.3574/1 (19.3), 0.3258 (22.0), 0.3480 (21.8); s6
  //     0.0516 (17.8), 0.0562, 0.0541; slow 0.0164 (7.0), 0.0179, 0.0117; medium 0.1182;
  //     teddy 0.2465, 0.0525, 0.0544 (where the prior yields, the data's velocity with the
  //     estimated depth is further off than the target)
  //   trend 1 + that Huber: s5 0.2807, 0.2784, 0.3731; s6 0.0463, 0.0615, 0.0603; slow 0.0096,
  //     0.0131, 0.0090; medium 0.1231; teddy 0.0713, 0.6013/101, 0.0678/8
  //   trend 1 + Huber ω 0.17 rad/s (10°/s), v 0.2: s5 0.2742 (10.0), 0.2862 (12.1), 0.2693
  //     (8.3); s6 0.0581, 0.0589, 0.0648; slow 0.0085, 0.0087, 0.0079; medium 0.1431; teddy
  //     0.2361/1, 0.2654/33, 0.0670
  // With the two-pass bootstrap (bootstrap_replay, run seed 0 unless said) defaults → trend 1:
  //   s5 seeds 0/1/2 0.2766/1 (16.4), 0.2356/1 (15.3), 0.2756/1 (16.2) → 0.3063/0 (9.4),
  //   0.3430/0 (12.6), 0.2728/1 (9.7); s6 0.0651 (7.6) → 0.0442 (5.3); slow 0.0095 (3.4) →
  //   0.0072 (2.5); medium 0.0298 (4.4) → 0.1764 (2.9); teddy --readout 0.020 0.0293 → 0.0208.
  // The trend brings the tracked velocity closer to the truth on every simulated sequence and
  // the ATE down on fast s6 and slow, but fast s5 stays behind rectify (its pose is off at steady
  // rates too: run seed 0, the per-frame rotation is 5 % short at median), seed 2 and medium get
  // worse, and so does teddy (global-shutter frames with an assumed readout); the Huber prior
  // trades slow for medium and fast s6. Both stay off by default.
  double aware_motion_trend = 0.0;
  double aware_motion_trend_window_s = 0.11;  // 0: the last tracked frame before the anchor
  // Aware mode: the trend's acceleration fitted to the tracked frames at most this long before
  // the frame (tracking/motion_trend.h; RsMotionAnchor::accel_valid) instead of the line through
  // two anchors' means; 0: the two anchors. With at least 4 frames and the fit's rotation
  // residual at most aware_motion_trend_fit_max_rms_rad (0: no limit), else the mean.
  // Why medium broke with the two-anchor trend (run seed 0, frames.csv against the dense truth):
  // frames 9–11, the last against keyframe 1, drift in rotation about x (the mean since the
  // anchor 16–35°/s off the truth's with the trend, 16–22°/s without); the two-anchor target,
  // in which the frame's own pose enters with 1 + κ ≈ 1.65, took that for an acceleration
  // (18–28°/s of trend where the true one is < 1°/s), the tracked velocity went 55–62°/s off,
  // keyframe 2 was rectified with it from frame 11, and frames 22–35 tracked a v pointing 90°
  // off (cosine ≈ 0). Not a gap, a relocalisation or a wrong anchor. The fit takes the
  // acceleration from frames already tracked only; without the residual gate it still carried
  // frame 10's jump into frame 11 (medium 0.0998 with a 0.2 s window, 0.0457 with 0.27 s; the
  // rotation residual is 3–12e-3 rad over frames 5–15 of medium, ≤ 2.8e-3 on fast s6, ≤ 1.1e-3
  // on slow). Measured (ATE m / lost, run seeds 0/1/2, sync; teddy = TUM fr3 teddy first 200
  // --readout 0.02; in brackets the tracked ω median error °/s, seed 0), trend 1, max rms 0.003:
  //   defaults (no trend): s5 0.2766/1, 0.2356/1, 0.2756/1 (16.4); s6 0.0651, 0.0762, 0.0806
  //     (7.6); slow 0.0095, 0.0102, 0.0084 (3.4); medium 0.0298, 0.0319, 0.0366 (4.4); teddy
  //     0.0293, 0.0332/1, 0.0165
  //   window 0.2 (5 or 6 frames: the 6th lies on the window's edge): s5 0.1687, 0.1741, 0.1685
  //     (8.9), none lost; s6 0.0435, 0.0437, 0.0650 (4.8); slow 0.0093, 0.0108, 0.0070 (2.9);
  //     medium 0.0288, 0.0315, 0.0273 (2.3); teddy 0.0250, 0.0273, 0.0192 (none lost); max rms
  //     0.002: s5 0.1687, s6 0.0491, slow 0.0093/0.0108/0.0070, medium 0.0275/0.0313/0.0277,
  //     teddy 0.0259
  //   window 0.21 (6 frames): s5 0.1840, 0.2011, 0.2972 (9.4); s6 0.0540, 0.0544, 0.0589 (5.3);
  //     slow 0.0061, 0.0086, 0.0072 (2.7); medium 0.0282, 0.0314, 0.0266 (2.2); teddy 0.0390,
  //     0.0408, 0.0168
  //   window 0.18 (5 frames): s5 0.3330, 0.2648, 0.1942; s6 0.0427, 0.0447, 0.0588; slow 0.0077,
  //     0.0097, 0.0073; medium 0.0287, 0.0317, 0.0285; teddy 0.0236, 0.0217/2, 0.0700
  //   window 0.21 with raw keyframes (aware_keyframe): s5 0.1250, 0.1185, 0.1217; s6 0.0922,
  //     0.0666, 0.0684; slow 0.0068, 0.0107, 0.0079; medium 0.0342, 0.0357, 0.0346; teddy 0.0363,
  //     0.0415/2, 0.0155
  //   window 0.2, gain (aware_motion_trend) 0.7: s5 0.1393, 0.2723/1, 0.3295; s6 0.0451, 0.0525,
  //     0.0580; slow 0.0081, 0.0086, 0.0076; medium 0.0260, 0.0289, 0.0278; teddy 0.0236,
  //     0.0153, 0.0198
  //   the two anchors' trend gated by the fit (aware_motion_trend_fit_target false, window
  //     0.21): s5 0.3063, 0.3424, 0.2729/1 (as ungated: the gate passes there); s6 0.0568,
  //     0.0449, 0.0539; slow 0.0072, 0.0083, 0.0078 (as ungated); medium 0.0259, 0.0285, 0.0276;
  //     teddy 0.0160, 0.0169, 0.0230
  //   window 0.2 with raw keyframes: s5 0.1481, 0.1170, 0.1266; s6 0.0860, 0.0857, 0.0601; slow
  //     0.0092, 0.0092, 0.0068; medium 0.0345, 0.0354, 0.0342; teddy 0.0143/2, 0.0147/3, 0.0230
  //   without the gate, window 0.2, seed 0: s6 0.0488, slow 0.0093, medium 0.0998
  // The gate alone mends medium, with either target. The fitted target with the 0.2 s window is
  // the only setting better than the defaults on the mean of the seeds of every sequence (fast
  // s5 0.170 vs 0.263 with no frame lost, s6 0.051 vs 0.074, slow 0.0090 vs 0.0094, medium
  // 0.0292 vs 0.0328, teddy 0.0238 vs 0.0263) and it brought the velocity closer to the truth
  // everywhere, but it is not better on every seed (slow seed 1, teddy seed 2), and the windows
  // of fixed frame counts either side of it scatter as much (fast s5, teddy): the seed-to-seed
  // spread of the runs is of the size of the differences. The gated two anchors are best on
  // slow and medium but leave fast s5 behind the defaults; raw keyframes bring fast s5 to
  // rectify's level but lose teddy frames and are worse on s6 and medium. Off by default.
  double aware_motion_trend_fit_window_s = 0.0;
  double aware_motion_trend_fit_max_rms_rad = 0.0;
  // Aware mode, with a fit window: the target from the fitted acceleration (true), or the
  // two-anchor trend where the fit's residual passes the gate and the mean elsewhere (false).
  bool aware_motion_trend_fit_target = true;
  double aware_motion_huber_v = 0.0;  // keyframe unit / s
  double aware_motion_huber_w = 0.0;  // rad / s
  // Aware mode: the levels coarser than this one tie the velocity to the pose (the motion
  // prior's infinite-weight limit; RsSE3Tracker::Options::free_velocity_coarsest_level): 6
  // parameters there instead of 12 under a 1e6 prior, which the coarse levels took up to 60
  // steps to settle. −1: tied at every level; 4 (the coarsest level): never (the former
  // behaviour, the default: tied levels made fast 150 s6 1–2.5 % worse, seeds 0–2). Measurements
  // (ATE, speed): README (aware-mode speed).
  int aware_free_velocity_coarsest_level = 4;
  // Aware mode: the levels that estimate the velocity do so relative to the motion prior's
  // target, ν = ν_tgt(T) + Δ (RsSE3Tracker::Options::velocity_relative_to_target, which has the
  // numbers): the same cost, better-scaled LM steps; tracking 3.5× → 2.2× the global-shutter
  // tracker's time in bench_tracking, ATE as good or better except fast s5, which moves with
  // float rounding alone.
  bool aware_velocity_relative_to_target = true;
  // Aware mode: the LM steps after a level's first evaluation keep its H and take each
  // evaluation's gradient (RsSE3Tracker::Options::hessian_per_level): the same minimum, cheaper
  // evaluations (2.2× → 2.0×), but slow s1 and medium got worse (0.0069 → 0.0111, 0.0291 →
  // 0.0342): off.
  bool aware_hessian_per_level = false;
  // Aware mode: the depth of the translation model when the tracked frame is rectified for the
  // depth update and keyframes (as translation_depth for rectify mode). The raw frames are
  // tracked against keyframes made from such images, so, unlike rectify mode's frames, they do
  // not share a plane's error with them (measured above: kf vs plane).
  RsTranslationDepth aware_translation_depth = RsTranslationDepth::kKeyframe;
  // Aware mode's depth update. Measured (ATE m / frames lost, `rsslam simulate --preset P
  // --frames N --seed S`, 640×480, t_r 30 ms; run seed 0, sync unless said; rectified → rows):
  //   fast 150 s5: 0.3041/56 → 0.2583/1; threaded 0.3903/0 → 0.2553/0; run seed 1 0.4047/0 →
  //                0.3091/0.
  //   fast 150 s6: 0.1065/0 → 0.1000/0; threaded 0.1139/0 → 0.0966/0; run seed 1 0.1090/0 →
  //                0.1097/0.
  //   medium 240 s1: 0.1453/0 → 0.1260/0; run seed 1 0.1466/0 → 0.1277/0.
  //   slow 150 s1: 0.0453/0 → 0.0453/0; run seed 1 0.0425/0 → 0.0441/0.
  // Keyframe depth against the simulator's (per keyframe median-scaled, estimates with variance
  // ≤ 0.01 and validity ≥ 10), fast s6: median relative error 5.7 % → 5.2 %, above 10 % for
  // 26 % → 20 % of them. Cost: bench_depth's steady update 1.3× the rectified frame's.
  // Those runs had the former tracker defaults (fixed prior 1e4, plane). With the motion prior
  // and the keyframe grid above, rows: slow 150 s1 0.0088/0, fast 150 s5 0.3600/0, fast 150 s6
  // 0.0710/0, medium 240 s1 0.1388/0 (rectify 0.0067/0, 0.2165/1, 0.1012/0, 0.1493/1).
  RsAwareDepth aware_depth = RsAwareDepth::kRows;
  // Aware mode's new keyframes: rectified with the tracked motion, or raw with the tracked
  // velocity (every consumer of a keyframe's pixels and depth then uses its row cameras:
  // tracking reference, depth update, propagation, point cloud; the Sim(3) alignment between
  // keyframes sees a raw current keyframe at its middle row's pose, loop/constraints.h).
  // Measured (ATE m / frames lost, run seeds 0, 1, 2, sync, 640×480, t_r 30 ms; rectified →
  // raw): fast 150 s5 0.3600/0, 0.2673/1, 0.2689/0 → 0.2436/0, 0.2341/0, 0.2390/0; fast 150 s6
  // 0.0710/0, 0.0714/0, 0.0773/0 → 0.1093/0, 0.1083/0, 0.1117/0; slow 150 s1 0.0088, 0.0099,
  // 0.0086 → 0.0101, 0.0112, 0.0098 (none lost); medium 240 s1 (seed 0) 0.1388/0 → 0.1634/0;
  // TUM fr3 teddy (first 200, --readout 0.02, seed 0) 0.0525/0 → 0.2252/0 (GS off: fast s5
  // 0.0026, s6 0.0110, slow 0.0056). Without loop closure (fast, seed 0): s5 0.3555 → 0.2462,
  // s6 0.0844 → 0.1140. The keyframes' velocity is that of one tracked readout, 8–12°/s off at
  // median on the fast preset (see raw_keyframe_velocity_max_dt_s): the row cameras carry that
  // error. Better on fast s5 only: rectified by default.
  RsAwareKeyframe aware_keyframe = RsAwareKeyframe::kRectified;
  // Aware mode: each tracked frame's mapping work (its depth update, and/or the new keyframe
  // made from it) waits for the next frame's tracking, and then uses the motion between the two
  // frames' tracked middle-row poses (T_kf_f [Exp(τ ω) | τ v] at τ = t_r / 2,
  // tracking/rs_projection.h) as the velocity, ν = ((T_mid_next).t / Δt, Log(R_mid_next) / Δt),
  // with the first-row pose moved so that the middle row stays where it was tracked (the middle
  // of the readout is where pose and velocity are determined together; a velocity error moves
  // the first-row pose by about the error times t_r / 2). Why (system/oracle.h experiments, fast
  // 150, run seed 0): the keyframe depth limits aware mode (the true depth in every new keyframe:
  // s5 0.277 → 0.027 m, s6 0.065 → 0.033), and its error grows from the velocity (with the true
  // depth up to 0.1 s and the velocity held at the truth the depth stays within 1–3 % at median;
  // without the true velocity it grows to 10–12 % in s5's bursts), while the tracked velocity,
  // held by the motion prior, lags the bursts (ω 16.4°/s off at median on s5, 7.6 on s6) and the
  // motion between consecutive tracked poses is closer (9.6 and 1.6°/s from the same run's poses;
  // 1.8 vs 4.0°/s in the run with this option on s6). The frame after it then tracks against
  // depth without this frame's update; a keyframe requested by frame f is made after frame f+1
  // was tracked against its parent (MapStage re-expresses f+1). Not after a loss, a keyframe
  // change or a gap longer than aware_next_velocity_max_dt_s (0: the work waits but keeps the
  // tracker's velocity). Measured (ATE m / frames lost, sync; fast run seeds 0/1/2, the others
  // seed 0; off → depth updates only (aware_next_velocity_keyframes false) → both):
  //   fast 150 s5: 0.2766/1, 0.2356/1, 0.2756/1 → 0.1945/0, 0.1921/0, 0.2446/0 → 0.2550/0 (s0)
  //   fast 150 s6: 0.0651, 0.0762, 0.0806 → 0.0360, 0.0433, 0.0572 → 0.4750/15 (s0)
  //   slow 150 s1 0.0095, 0.0102, 0.0084 → 0.0161, 0.0101, 0.0155; medium 240 s1 0.0298,
  //   0.0319 (run seeds 0, 1) → 0.0616, 0.0557; TUM fr3 teddy (first 200, --readout 0.02)
  //   0.0293/0, 0.0332/1, 0.0165/0 → 0.0171/0, 0.0243/18, 0.0320/0
  //   the wait alone (max dt 0): fast s5 0.2066/0, s6 0.0721, slow 0.0077, medium 0.0460
  //   keyframes only: fast s6 0.2254; the velocity between first-row poses instead of middle
  //   rows (depth only): s5 0.2565, s6 0.1069, slow 0.0350, medium 0.0385; only its ω (v from the
  //   tracker): s5 0.2362, s6 0.0526, slow 0.0204, medium 0.0584.
  //   depth updates waiting but new keyframes made at once (not held): fast s5 0.0479 with 123
  //   frames lost (from frame 27), s6 0.1033, slow 0.0310, medium 0.0410 (so the keyframe's
  //   one-frame wait is part of what helps; not understood).
  // Keyframes keep the tracker's velocity best: the frames after are tracked with it, and a
  // keyframe image rectified with another velocity than theirs disagrees with them (the true
  // velocity for the mapping alone, with the tracked pose, made s6 worse too: 0.12). Better on
  // the fast preset and teddy, worse on slow and medium (the wait costs medium 0.030 → 0.046 by
  // itself): off by default.
  bool aware_next_velocity = false;
  double aware_next_velocity_max_dt_s = 0.07;
  bool aware_next_velocity_depth = true;       // ... for the depth updates
  bool aware_next_velocity_keyframes = false;  // ... for the new keyframes
  // Raw keyframes: their velocity, first the one they were tracked with, is replaced by the
  // motion from their first row to the next frame's first row when that frame comes at most
  // this long after (≤ 0: kept as tracked). The tracked velocity of one readout is off by a
  // median 8–12°/s on the fast preset (up to 26°/s in bursts of 150–190°/s; run seed 0, against
  // the simulator's 1 kHz ground truth), enough to bend a keyframe's rows by a few pixels; the
  // motion to the next frame spans the readout. Measured with 0.05 (run seed 0, sync): the
  // keyframes' angular velocity error fell to 2–3°/s outside the bursts but not in them, and
  // ATE got worse, fast 150 s5 0.2436 → 0.3622, fast 150 s6 0.1093 → 0.3278 (no frame lost;
  // the keyframe's pixels keep the inverse depth propagated with the tracked velocity). Off.
  double raw_keyframe_velocity_max_dt_s = 0.0;
  rs::RectifierOptions rectifier;  // plane depth 1 = the keyframe's mean depth (keyframe units)
  void Check() const;
};

// How System runs its stages (system.h). Both runners use the same algorithms and options.
enum class RunnerMode {
  kSynchronous,  // every stage in the caller's thread, in order: bit-reproducible for a seed
  kThreaded,     // tracking in the caller's thread, mapping and graph optimisation in two more
};
const char* ToString(RunnerMode mode);
RunnerMode ParseRunnerMode(const std::string& s);  // "sync" | "threaded"; InputError otherwise

struct RunnerOptions {
  RunnerMode mode = RunnerMode::kSynchronous;
  // Threaded: tracked frames waiting for the mapping thread. When it is full a frame's depth
  // update is dropped (tracking never waits for it); a new-keyframe request waits for a place.
  // Two frames absorb one slow update (a keyframe's propagation) without dropping.
  int mapping_queue_frames = 2;
  // Threaded: tracking waits while more than this many tracked frames are not mapped yet, so
  // it tracks against a map at most this many depth updates old. 1 overlaps tracking of one
  // frame with mapping of the previous one (the speed of two cores). Measured on the medium
  // preset, 640×480, 150 frames, no loop closure: ATE 0.058 m with 1, 0.054–0.097 m with no
  // bound (frames tracked against ever older depth), 0.036–0.039 m synchronous over seeds 2–4.
  // 0: lockstep (tracking waits for each update; as the synchronous runner, for tests);
  // −1: never waits, the mapping queue drops the oldest depth update when full.
  int max_mapping_lag_frames = 1;
  // Threaded: during the bootstrap (SystemOptions::bootstrap_frames after a (re)initialisation)
  // tracking waits for every depth update (lockstep), as the synchronous runner, which then
  // gives the synchronous bootstrap bit for bit. The bootstrap decides much of a run's accuracy,
  // and one update of staleness gives another one: with this the threaded runner inherits the
  // synchronous runner's, for better or worse. Measured (`rsslam run`, ATE m; lag 1 throughout
  // → lockstep bootstrap; sync): `rsslam simulate --preset slow --frames 150 --seed 1` gs, run
  // seeds 0/1/2: 0.0129/0.0145/0.0138 → 0.0057/0.0070/0.0064 (sync 0.0056/0.0069/0.0064); rs
  // (rolling shutter off) seed 0: 0.0328 → 0.0345/0.0341 (sync 0.0368); TUM fr3_teddy first 200,
  // run seeds 0/1/2: 0.0503/0.0298/0.0555 → 0.1286 with frame 185 lost (3 of 3 runs) /0.0431/0.0561
  // (sync 0.0499/0.0364/0.0508); bench_system (medium 150): 2.6 mm → 11.65 mm (sync 11.7 mm).
  // Off by default: it removes the threaded runner's 2× gap on the slow preset but loses a
  // frame on teddy and gives up the medium preset's better bootstrap.
  bool lockstep_bootstrap = false;
  // Threaded: threads of the depth update and propagation in the mapping thread (in place of
  // depth.num_threads, which the synchronous runner uses; the result does not depend on it).
  // Tracking and mapping already keep both cores busy, and the update's own threads (started
  // per call, three calls per update) on top of them oversubscribed the cores.
  int mapping_depth_threads = 1;
  // Threaded: the optimisation thread's nice value is raised by this much (Linux; 0: as the
  // other two). Constraint search and solves come in bursts after each keyframe and may wait;
  // run at the same priority they took cycles from tracking and mapping, which may not.
  int graph_thread_nice = 0;
  void Check() const;
};

struct RelocalisationOptions {
  int max_candidates = 5;  // keyframes tried per lost frame, nearest to the last good pose first
  void Check() const;
};

// When a tracked frame counts as lost beyond the tracker's own criteria. Real cameras (noise,
// blur, compression, unmodelled rolling shutter) converge to mean costs of 3–6 where synthetic
// frames sit near 1, so one absolute cost limit is either too strict for the first or too loose
// for the second: the limit is the tracker's max_final_cost or this factor times the median cost
// of the last good frames, whichever is larger. A wrong minimum costs several times more than
// its neighbours.
struct LossOptions {
  double max_cost_over_median = 2.0;  // lost above this × the median of recent final costs
  int cost_history_frames = 15;       // recent tracked frames whose costs form the median
  void Check() const;
};

// Sim(3) constraints between keyframes and loop closure (DESIGN.md §5 "Keyframes and graph").
// When a keyframe is finished (a newer one was made, so its depth is final) it is aligned with
// its parent and with keyframes near it in pose and view direction (loop/constraints.h), and the
// pose graph is optimised so that the following frames are written with corrected keyframe poses.
struct LoopOptions {
  // false: only the odometry edges of keyframe creation, optimised once at the end (LSD-SLAM's
  // graph without constraint search).
  bool enabled = true;
  // The Sim(3) alignment with the parent replaces the odometry edge (built from the SE(3)
  // tracking and the depth normalisation) when it passes the reciprocal check; true keeps both.
  bool keep_odometry_edge = false;
  // Optimise the pose graph after every this many finished keyframes (and whenever a loop
  // constraint is added).
  int optimise_every_keyframes = 1;
  // A constraint closes a loop when the keyframes' ids differ by more than this (nearer ones
  // are counted as neighbour constraints).
  int min_loop_id_gap = 10;
  // The alignment data (tracking reference, image and depth pyramids, ~8 MB at 640 x 480) of
  // this many recently used finished keyframes is kept for later constraints: building it costs
  // more than the two alignments of a constraint, and candidates are mostly recent keyframes
  // (medium preset: 41 builds instead of 102 with 8). 0: built for every constraint.
  int alignment_cache_keyframes = 8;
  loop::ConstraintOptions constraints;
  void Check() const;  // throws InputError
};

// Two-pass bootstrap (system/bootstrap_replay.h): a probe run over the first frames, whose
// converged depth, carried back into the first frame, is where the run then starts.
struct BootstrapReplayOptions {
  // Frames the probe runs at most (0: no replay, the random initial depth as LSD-SLAM). TUM
  // fr3_teddy first 200 (rolling shutter off, run seeds 0/1/2, ATE m): 0.0499/0.0364/0.0508
  // without, 0.0430 (seed 0) with 30, 0.0261/0.0350/0.0288 with 40, 0.0269/0.0186/0.0251 with 60:
  // the probe's depth needs two to three keyframes of baseline to have converged.
  int frames = 60;
  // ... and stops when it makes a keyframe after this many (fast motion: later keyframes no
  // longer see the first frame, and the probe's time would be spent for nothing).
  int max_keyframes = 4;
  // The newest probe keyframe whose depth, carried into the first frame, covers at least this
  // fraction of the first keyframe's own estimates is used (the first keyframe's own depth when
  // none does). Fast preset seed 5 after 60 frames: keyframes 3–7 cover 0–0.3 %, 2 24 %, 1 55 %;
  // teddy: keyframe 3 64 %.
  float min_coverage = 0.6f;
  void Check() const;  // throws InputError
};

struct SystemOptions {
  PinholeCamera camera;         // pinhole camera of the (undistorted) input images
  RollingShutterTiming timing;  // from the calibration (t_r = 0: global shutter)
  uint64_t seed = 0;            // random initial depth of the first keyframe (LSD-SLAM)
  TrackingReference::Options reference;
  SE3Tracker::Options tracking;
  RecoveryOptions recovery;
  depth::DepthOptions depth;
  depth::KeyframeSelectionOptions keyframes;
  optim::PoseGraphOptions pose_graph;
  RollingShutterOptions rolling_shutter;
  RelocalisationOptions relocalisation;
  LossOptions loss;
  LoopOptions loop;
  RunnerOptions runner;
  BootstrapReplayOptions bootstrap_replay;
  // Frames after (re)initialisation during which low tracking quality is not reported as loss:
  // the random initial depth has to converge first (LSD-SLAM's bootstrap).
  int bootstrap_frames = 20;
  // During the bootstrap, the first keyframe may be replaced (when the keyframe criterion asks for
  // it) once this many frames have refined its random depth; bootstrap_frames or more: only after
  // the bootstrap (LSD-SLAM). Fast motion leaves the first keyframe's view within the bootstrap
  // (fast preset: 60° in 20 frames, 20 % of its points still visible), and a keyframe propagated
  // that late is too sparse to track: 117 of 150 frames were lost on the fast preset (global
  // shutter) with keyframes held back for the whole bootstrap, none with 8.
  int bootstrap_keyframe_updates = 8;
  // ... and only when fewer than this fraction of its points are still in view (leaving the view,
  // not the distance travelled, is what cannot wait; with 0.7 or without this limit the loop
  // preset's keyframes moved so that its loop was no longer found; fast preset GS with 0.5:
  // none of 150 frames lost, ATE 0.012 m = 0.26 %).
  float bootstrap_keyframe_max_usage = 0.5f;
  // A frame where fewer than this fraction of pixels have |∇I| ≥ depth.stereo.min_gradient (all
  // black, all white, lens cap on, badly out of focus) is reported lost ("no texture") without
  // tracking, and no map is (re)initialised from it: direct tracking has nothing to align there
  // and would otherwise write the last pose again or an arbitrary one.
  double min_textured_fraction = 0.002;
  void Check() const;  // throws InputError
};

}  // namespace rsslam::system

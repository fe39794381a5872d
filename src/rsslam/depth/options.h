// Tunables of the semi-dense depth estimation (LSD-SLAM's mapping). Inverse-depth quantities are
// in the keyframe's normalised units (mean inverse depth 1, see Normalise()), so the defaults are
// LSD-SLAM's. Pixels are level-0 pixels, intensities grey levels in [0, 255].
#pragma once

#include <cstdint>

#include "rsslam/util/option_spec.h"

namespace rsslam::depth {

// The observation variance of a stereo match (eqs. 2.19–2.21).
struct StereoNoise {
  float sigma_line_px = 0.25f;       // σ_l: epipolar-line positioning error from the pose (2.19)
  float sigma_intensity = 2.0f;      // σ_i: image noise (2.20)
  float var_subpixel_px2 = 0.05f;    // discretisation error after sub-pixel refinement
  float var_no_subpixel_px2 = 0.5f;  // ... and without it (match at the end of the line)
  template <class V>
  void Visit(V& v) {
    v(sigma_line_px, Opt("sigma_line_px", "Epipolar-line error (eq. 2.19)").Unit("px").Min(0));
    v(sigma_intensity, Opt("sigma_intensity", "Image noise (eq. 2.20)").Unit("grey").Above(0));
    v(var_subpixel_px2, Opt("var_subpixel_px2", "Sub-pixel match variance").Unit("px^2").Min(0));
    v(var_no_subpixel_px2,
      Opt("var_no_subpixel_px2", "Variance without refinement").Unit("px^2").Min(0));
  }
};

// Rolling-shutter frames: the match's row is found by a fixed point (row_stereo.h).
struct RowSearchOptions {
  float row_tolerance = 1.0f;  // rows: the search stops when the match row moves less
  int row_max_searches = 3;    // searches per pixel at most
  template <class V>
  void Visit(V& v) {
    v(row_tolerance, Opt("row_tolerance", "Stop when the match row moves less").Unit("px").Min(0));
    v(row_max_searches, Opt("row_max_searches", "Searches per pixel at most").Min(1));
  }
};

struct StereoOptions {
  float min_gradient = 5.0f;         // candidate pixels: |∇I_kf| at least this (grey/px)
  float min_grad_along_line = 2.0f;  // |∇I_kf · l| at least this (grey/px)
  float min_grad_line_cos = 0.3f;    // |cos| of the angle between gradient and epipolar line
  float min_parallax_px = 1.0f;      // epipolar-line length from infinity to the current idepth
  float prior_sigmas = 2.0f;         // search the prior's ±k σ interval
  float new_max_idepth = 10.0f;      // search [0, this × mean idepth] for pixels without prior
  float max_search_px = 30.0f;       // crop longer lines (keeping the far end), as LSD-SLAM
  float min_search_px = 3.0f;        // pad shorter ones symmetrically
  float min_magnification = 0.7f;    // accepted range of the keyframe-to-frame pixel scale
  float max_magnification = 1.4f;
  int short_line_skip_frames = 3;
  float max_ssd = 1000.0f;  // 5-sample SSD at the sub-pixel minimum must be below
  float best_ratio = 1.5f;  // a non-adjacent second best must be this much worse
  StereoNoise noise;
  RowSearchOptions rows;
  void Check() const;  // throws InputError
  template <class V>
  void Visit(V& v) {
    v(min_gradient, Opt("min_gradient", "Candidate pixels' gradient").Unit("grey/px").Above(0));
    v(min_grad_along_line,
      Opt("min_grad_along_line", "Gradient along the line").Unit("grey/px").Min(0));
    v(min_grad_line_cos, Opt("min_grad_line_cos", "|cos| gradient to line").Min(0).Below(1));
    v(min_parallax_px, Opt("min_parallax_px", "Epipolar line length at least").Unit("px").Min(0));
    v(prior_sigmas, Opt("prior_sigmas", "Search the prior's +-k sigma").Above(0));
    v(new_max_idepth, Opt("new_max_idepth", "Search up to this x mean idepth").Above(0));
    v(max_search_px, Opt("max_search_px", "Longest search").Unit("px").Range(1, 200));
    v(min_search_px, Opt("min_search_px", "Shortest search").Unit("px").Range(1, 200));
    v(min_magnification, Opt("min_magnification", "Pixel scale at least").Above(0));
    v(max_magnification, Opt("max_magnification", "Pixel scale at most").Above(0));
    v(short_line_skip_frames, Opt("short_line_skip_frames", "Skip after a short line").Range(0, 255));
    v(max_ssd, Opt("max_ssd", "5-sample SSD below").Above(0));
    v(best_ratio, Opt("best_ratio", "Second best this much worse").Min(1));
    v.Group(noise, "noise");
    v.Group(rows, "rows");
  }
};

struct FusionOptions {
  float diff_sigmas2 = 1.0f;  // observation ≠ prior when diff² > this × (var + obs var)
  float success_var_inflation = 1.01f;  // prior variance × this before fusing (prediction noise)
  float fail_var_inflation = 1.1f;      // prior variance × this on a failed match / outlier
  float max_var = 0.25f;                // estimates with a larger variance are dropped
  uint8_t validity_initial = 5;         // validity of a freshly created estimate
  uint8_t validity_increment = 5;       // added per fused observation
  uint8_t validity_max = 25;            // cap (5 + 20 as LSD-SLAM's VALIDITY_COUNTER_MAX(+VAR))
  int8_t blacklist_min = -1;            // no new estimates where blacklist < this
  void Check() const;
  template <class V>
  void Visit(V& v) {
    v(diff_sigmas2, Opt("diff_sigmas2", "Observation differs above this x variance").Above(0));
    v(success_var_inflation, Opt("success_var_inflation", "Variance x this before fusing").Min(1));
    v(fail_var_inflation, Opt("fail_var_inflation", "Variance x this on a failed match").Min(1));
    v(max_var, Opt("max_var", "Drop estimates above this variance").Above(0));
    v(validity_initial, Opt("validity_initial", "Validity of a new estimate"));
    v(validity_increment, Opt("validity_increment", "Added per fused observation").Min(1));
    v(validity_max, Opt("validity_max", "Validity cap"));
    v(blacklist_min, Opt("blacklist_min", "No new estimates below this blacklist count"));
  }
};

struct RegularizeOptions {
  int radius = 2;                   // window (2r+1)²
  float compatible_sigmas2 = 1.0f;  // neighbour used when diff² < this × (var + var_n)
  int keep_min_validity_sum = 24;   // drop estimates whose window validity sum is lower
  bool fill_holes = true;
  int fill_min_validity_sum = 30;  // fill a candidate hole when its window sum reaches this
  float fill_var = 0.125f;         // variance of a filled hole (LSD's VAR_RANDOM_INIT_INITIAL)
  // Run the window loops with 8 lanes (AVX2) where the CPU has it (checked at run time), else
  // 4 (SSE2). Both give the plain per-pixel loop's results bit for bit; false is for the tests.
  bool allow_avx2 = true;
  void Check() const;
  template <class V>
  void Visit(V& v) {
    v(radius, Opt("radius", "Window radius").Unit("px").Range(1, 5));
    v(compatible_sigmas2, Opt("compatible_sigmas2", "Neighbour used below this").Above(0));
    v(keep_min_validity_sum, Opt("keep_min_validity_sum", "Drop below this sum").Min(0));
    v(fill_holes, Opt("fill_holes", "Fill holes"));
    v(fill_min_validity_sum, Opt("fill_min_validity_sum", "Fill at this sum").Min(0));
    v(fill_var, Opt("fill_var", "Variance of a filled hole").Above(0));
    v(allow_avx2, Opt("allow_avx2", "Use the AVX2 kernel where the CPU has it"));
  }
};

struct PropagateOptions {
  float var_prediction = 0.0001f;  // σ_p² added to (d1/d0)⁴ σ0² (pose/prediction uncertainty)
  float occlusion_sigmas2 = 1.0f;  // two estimates collide when diff² > this × (var1 + var2)
  float max_color_diff2 = 1600.0f;     // |I_old − I_new|² must stay below this + k |∇I_new|²
  float max_color_diff2_grad = 0.25f;  // k
  void Check() const;
  template <class V>
  void Visit(V& v) {
    v(var_prediction, Opt("var_prediction", "Prediction variance added").Min(0));
    v(occlusion_sigmas2, Opt("occlusion_sigmas2", "Collision above this").Above(0));
    v(max_color_diff2, Opt("max_color_diff2", "Colour difference^2 below").Above(0));
    v(max_color_diff2_grad, Opt("max_color_diff2_grad", "... plus this x |grad|^2").Min(0));
  }
};

struct InitOptions {
  float random_min = 0.5f, random_max = 1.5f;  // uniform random inverse depth range
  float random_var = 0.125f;                   // its variance
  float ground_truth_var = 0.0001f;            // variance given to ground-truth inverse depth
  // Validity count of every random and ground-truth estimate (LSD-SLAM gives both 20): with 0
  // the first regularisation removes the whole random map (docs/experiments.md).
  uint8_t initial_validity = 20;
  void Check() const;
  template <class V>
  void Visit(V& v) {
    v(random_min, Opt("random_min", "Random inverse depth from").Above(0));
    v(random_max, Opt("random_max", "... to").Above(0));
    v(random_var, Opt("random_var", "Its variance").Above(0));
    v(ground_truth_var, Opt("ground_truth_var", "Variance of given depth").Above(0));
    v(initial_validity, Opt("initial_validity", "Validity of the random depth"));
  }
};

struct DepthOptions {
  StereoOptions stereo;
  FusionOptions fusion;
  RegularizeOptions regularize;
  PropagateOptions propagate;
  InitOptions init;
  float min_mean_parallax_px = 0.5f;  // a frame whose fx·|t|·mean idepth is lower is skipped
  int num_threads = 2;  // rows of the stereo update are split over this many threads (1 = none);
                        // the result does not depend on it (pixels are independent)
  void Check() const;
  template <class V>
  void Visit(V& v) {
    v.Group(stereo, "stereo");
    v.Group(fusion, "fusion");
    v.Group(regularize, "regularize");
    v.Group(propagate, "propagate");
    v.Group(init, "init");
    v(min_mean_parallax_px,
      Opt("min_mean_parallax_px", "Skip frames with less parallax").Unit("px").Min(0));
    v(num_threads, Opt("num_threads", "Threads of the depth update").Range(1, 64));
  }
};

struct KeyframeSelectionOptions {
  float dist_weight = 4.0f;   // weight of |t_f_kf| × mean idepth
  float usage_weight = 3.0f;  // weight of (1 − usage)
  // New keyframe when (w_d d)² + (w_u (1−u))² exceeds this; 0: the back end's own
  // (system::KeyframeSelection).
  float threshold = 0.0f;
  // Also a new keyframe when a frame's tracking cost passes this times that of the first frame
  // tracked on its keyframe (DSO's residual rule); 0: the back end's (filter none, window 3).
  float cost_factor = 0.0f;
  void Check() const;
  template <class V>
  void Visit(V& v) {
    v(dist_weight, Opt("dist_weight", "Weight of the distance").Min(0));
    v(usage_weight, Opt("usage_weight", "Weight of 1 - usage").Min(0));
    v(threshold,
      Opt("threshold", "New keyframe above this (0: the back end's, filter 1, window 0.25)").Min(0));
    v(cost_factor, Opt("cost_factor", "New keyframe when the tracking cost passes this times "
                                      "the keyframe's first (0: the back end's, filter none, "
                                      "window 3)")
                       .Min(0));
  }
};

}  // namespace rsslam::depth

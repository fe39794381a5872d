#include "rsslam/depth/options.h"

#include <cmath>
#include <string>

#include "rsslam/util/error.h"

namespace rsslam::depth {
namespace {
void Require(bool ok, const std::string& what) {
  if (!ok) throw InputError("", 0, "depth options: " + what);
}
bool Pos(float v) { return std::isfinite(v) && v > 0; }
}  // namespace

void StereoOptions::Check() const {
  Require(Pos(min_gradient), "stereo.min_gradient must be > 0");
  Require(min_grad_along_line >= 0, "stereo.min_grad_along_line must be >= 0");
  Require(min_grad_line_cos >= 0 && min_grad_line_cos < 1, "stereo.min_grad_line_cos in [0, 1)");
  Require(min_parallax_px >= 0, "stereo.min_parallax_px must be >= 0");
  Require(Pos(prior_sigmas), "stereo.prior_sigmas must be > 0");
  Require(Pos(new_max_idepth), "stereo.new_max_idepth must be > 0");
  Require(max_search_px >= min_search_px && min_search_px >= 1 && max_search_px <= 200,
          "stereo: need 1 <= min_search_px <= max_search_px <= 200");
  Require(Pos(min_magnification) && max_magnification > min_magnification,
          "stereo: need 0 < min_magnification < max_magnification");
  Require(Pos(max_ssd), "stereo.max_ssd must be > 0");
  Require(short_line_skip_frames >= 0 && short_line_skip_frames <= 255,
          "stereo.short_line_skip_frames must be in [0, 255]");
  Require(best_ratio >= 1, "stereo.best_ratio must be >= 1");
  Require(sigma_line_px >= 0 && Pos(sigma_intensity), "stereo: sigmas must be positive");
  Require(var_subpixel_px2 >= 0 && var_no_subpixel_px2 >= 0, "stereo: variances must be >= 0");
  Require(row_tolerance >= 0, "stereo.row_tolerance must be >= 0");
  Require(row_max_searches >= 1, "stereo.row_max_searches must be >= 1");
}

void FusionOptions::Check() const {
  Require(diff_sigmas2 > 0, "fusion.diff_sigmas2 must be > 0");
  Require(success_var_inflation >= 1 && fail_var_inflation >= 1,
          "fusion: variance inflation factors must be >= 1");
  Require(Pos(max_var), "fusion.max_var must be > 0");
  Require(validity_initial <= validity_max && validity_increment > 0,
          "fusion: need validity_initial <= validity_max and validity_increment > 0");
}

void RegularizeOptions::Check() const {
  Require(radius >= 1 && radius <= 5, "regularize.radius must be in [1, 5]");
  Require(compatible_sigmas2 > 0, "regularize.compatible_sigmas2 must be > 0");
  Require(keep_min_validity_sum >= 0 && fill_min_validity_sum >= 0,
          "regularize: validity sums must be >= 0");
  Require(Pos(fill_var), "regularize.fill_var must be > 0");
}

void PropagateOptions::Check() const {
  Require(var_prediction >= 0, "propagate.var_prediction must be >= 0");
  Require(occlusion_sigmas2 > 0, "propagate.occlusion_sigmas2 must be > 0");
  Require(max_color_diff2 > 0 && max_color_diff2_grad >= 0, "propagate: colour limits");
}

void InitOptions::Check() const {
  Require(Pos(random_min) && random_max > random_min, "init: need 0 < random_min < random_max");
  Require(Pos(random_var) && Pos(ground_truth_var), "init: variances must be > 0");
}

void DepthOptions::Check() const {
  stereo.Check();
  fusion.Check();
  regularize.Check();
  propagate.Check();
  init.Check();
  Require(init.initial_validity <= fusion.validity_max,
          "init.initial_validity must be <= fusion.validity_max");
  Require(min_mean_parallax_px >= 0, "min_mean_parallax_px must be >= 0");
  Require(num_threads >= 1 && num_threads <= 64, "num_threads must be in [1, 64]");
}

void KeyframeSelectionOptions::Check() const {
  Require(dist_weight >= 0 && usage_weight >= 0, "keyframe selection weights must be >= 0");
  Require(Pos(threshold), "keyframe selection threshold must be > 0");
}

}  // namespace rsslam::depth

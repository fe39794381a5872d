#include "rsslam/depth/depth_update.h"

#include <algorithm>
#include <cmath>

#include "rsslam/util/parallel_rows.h"
#include "rsslam/depth/regularize.h"
#include "rsslam/depth/row_stereo.h"
#include "rsslam/depth/stereo.h"

namespace rsslam::depth {

float MeanIdepth(const DepthMap& depth) {
  double sum = 0;
  size_t n = 0;
  for (size_t i = 0; i < depth.size(); ++i) {
    if (depth.valid[i]) {
      sum += depth.idepth[i];
      ++n;
    }
  }
  return n > 0 && sum > 0 ? static_cast<float>(sum / n) : 1.0f;
}

bool HasEnoughBaseline(const SE3& T_f_kf, float mean_idepth, const PinholeCamera& camera,
                       const DepthOptions& options) {
  const double parallax_px = camera.fx * T_f_kf.translation().norm() * mean_idepth;
  return parallax_px >= options.min_mean_parallax_px && parallax_px > 0;
}

int ChooseStereoReference(const std::vector<SE3>& T_f_kf, float mean_idepth,
                          const PinholeCamera& camera, const DepthOptions& options) {
  for (int i = static_cast<int>(T_f_kf.size()) - 1; i >= 0; --i) {
    if (HasEnoughBaseline(T_f_kf[i], mean_idepth, camera, options)) return i;
  }
  return -1;
}

namespace {

// Fuses one search result into pixel i (LSD-SLAM's observeDepthCreate / observeDepthUpdate).
void ApplyObservation(StereoStatus status, const StereoObservation& obs, const FusionOptions& o,
                      int i, DepthMap* dm, UpdateStats* st) {
  if (!dm->valid[i]) {
    if (status == StereoStatus::kOk) {
      dm->valid[i] = 1;
      dm->idepth[i] = dm->idepth_smoothed[i] = obs.idepth;
      dm->idepth_var[i] = obs.var;
      dm->validity[i] = o.validity_initial;
      ++st->created;
    } else if (status == StereoStatus::kNoMatch || status == StereoStatus::kAmbiguous) {
      // Repeated failures on a pixel without an estimate stop further attempts to create one.
      if (dm->blacklist[i] > -100) --dm->blacklist[i];
      status == StereoStatus::kNoMatch ? ++st->no_match : ++st->not_usable;
    } else {
      ++st->not_usable;
    }
    return;
  }
  float& d = dm->idepth[i];
  float& var = dm->idepth_var[i];
  auto inflate_on_failure = [&] {
    var *= o.fail_var_inflation;
    if (var > o.max_var) {
      dm->valid[i] = 0;
      if (dm->blacklist[i] > -100) --dm->blacklist[i];
      ++st->invalidated;
    }
  };
  switch (status) {
    case StereoStatus::kOk: {
      const float diff = obs.idepth - d;
      if (diff * diff > o.diff_sigmas2 * (var + obs.var)) {
        ++st->outliers;
        inflate_on_failure();
        return;
      }
      // Kalman update of the prior (inflated by the prediction noise) with the observation.
      const float prior_var = var * o.success_var_inflation;
      const float w = prior_var / (prior_var + obs.var);
      d = d + w * diff;
      var = prior_var * obs.var / (prior_var + obs.var);
      dm->idepth_smoothed[i] = d;
      dm->validity[i] = static_cast<uint8_t>(
          std::min<int>(o.validity_max, dm->validity[i] + o.validity_increment));
      ++st->fused;
      return;
    }
    case StereoStatus::kNoMatch:
      ++st->no_match;
      inflate_on_failure();
      return;
    default:
      ++st->not_usable;
      return;
  }
}

// The per-pixel loop of ObserveDepth and ObserveDepthRows; search(gx, gy, x, y, d_min, d_max,
// d_ref, &obs, &st) runs one pixel's stereo search.
template <typename Search>
UpdateStats ObserveWith(const ImageF& f_image, const SE3& T_f_kf, const DepthOptions& options,
                        Keyframe* kf, const Search& search) {
  DepthMap& dm = kf->depth;
  const ImageF& kf_image = kf->frame.image(0);
  RSSLAM_CHECK(f_image.SameSize(kf_image) && dm.width == kf_image.width() &&
               dm.height == kf_image.height());
  UpdateStats total;
  const float mean_idepth = MeanIdepth(dm);
  if (!HasEnoughBaseline(T_f_kf, mean_idepth, kf->frame.camera, options)) {
    total.skipped_no_baseline = true;
    return total;
  }
  const StereoOptions& so = options.stereo;
  const float min_g2 = so.min_gradient * so.min_gradient;
  const float new_max = so.new_max_idepth * mean_idepth;
  const int w = dm.width, h = dm.height;
  std::vector<UpdateStats> per_thread(std::max(1, options.num_threads));
  ParallelRows(h, options.num_threads, [&](int t, int y0, int y1) {
    UpdateStats& st = per_thread[t];
    std::vector<float> gx_row(w), gy_row(w);
    std::vector<uint8_t> candidate_row(w);
    for (int y = std::max(y0, 2); y < std::min(y1, h - 2); ++y) {
      // Interior rows and columns: the central differences of image/'s Gradients() (gradient.h),
      // a whole row at a time (vectorised), then the candidates alone.
      const float* up = kf_image.row(y - 1);
      const float* r = kf_image.row(y);
      const float* dn = kf_image.row(y + 1);
      for (int x = 2; x < w - 2; ++x) {
        const float gx = 0.5f * (r[x + 1] - r[x - 1]), gy = 0.5f * (dn[x] - up[x]);
        gx_row[x] = gx;
        gy_row[x] = gy;
        candidate_row[x] = gx * gx + gy * gy >= min_g2;  // false for invalid (NaN) pixels
      }
      for (int x = 2; x < w - 2; ++x) {
        if (!candidate_row[x]) continue;
        const float gx = gx_row[x], gy = gy_row[x];
        const int i = dm.index(x, y);
        float d_min, d_max, d_ref;
        if (dm.valid[i] && dm.stereo_skip[i] > 0) {
          --dm.stereo_skip[i];
          ++st.waiting;
          continue;
        }
        if (dm.valid[i]) {
          const float sd = std::sqrt(dm.idepth_var[i]);
          d_ref = dm.idepth[i];
          d_min = d_ref - so.prior_sigmas * sd;
          d_max = d_ref + so.prior_sigmas * sd;
        } else {
          if (dm.blacklist[i] < options.fusion.blacklist_min) continue;
          d_min = 0.0f;
          d_max = new_max;
          d_ref = mean_idepth;
        }
        ++st.candidates;
        StereoObservation obs;
        const StereoStatus status = search(gx, gy, x, y, d_min, d_max, d_ref, &obs, &st);
        const int fused_before = st.fused;
        ApplyObservation(status, obs, options.fusion, i, &dm, &st);
        if (st.fused > fused_before && obs.line_length_px < so.min_search_px) {
          dm.stereo_skip[i] = static_cast<uint8_t>(so.short_line_skip_frames);
        }
      }
    }
  });
  for (const UpdateStats& s : per_thread) {
    total.candidates += s.candidates;
    total.created += s.created;
    total.fused += s.fused;
    total.outliers += s.outliers;
    total.no_match += s.no_match;
    total.not_usable += s.not_usable;
    total.invalidated += s.invalidated;
    total.waiting += s.waiting;
    total.row_researches += s.row_researches;
  }
  return total;
}

}  // namespace

UpdateStats ObserveDepth(const Frame& frame, const SE3& T_f_kf, const DepthOptions& options,
                         Keyframe* kf, const StereoBrightness& brightness) {
  // A raw rolling-shutter keyframe: its rows' cameras against the frame's one pose.
  if (kf->rows.moving()) {
    return ObserveDepthRows(frame.image(0), {T_f_kf.Inverse(), Vec6::Zero(), {}}, options, kf,
                            brightness);
  }
  const ImageF& kf_image = kf->frame.image(0);
  const ImageF& f_image = frame.image(0);
  StereoGeometry geo = StereoGeometry::Make(kf->frame.camera, T_f_kf);
  geo.brightness = brightness;
  const StereoOptions& so = options.stereo;
  return ObserveWith(f_image, T_f_kf, options, kf,
                     [&](float gx, float gy, int x, int y, float d_min, float d_max, float d_ref,
                         StereoObservation* obs, UpdateStats*) {
                       return SearchEpipolar(kf_image, gx, gy, f_image, geo, x, y, d_min, d_max,
                                             d_ref, so, obs);
                     });
}

UpdateStats ObserveDepthRows(const ImageF& raw_image, const RowMotion& motion,
                             const DepthOptions& options, Keyframe* kf,
                             const StereoBrightness& brightness) {
  const ImageF& kf_image = kf->frame.image(0);
  // The baseline test with the first row's pose, as the rectified frame's (rectified to t_f).
  const SE3 T_f_kf = motion.T_kf_f.Inverse();
  const RowStereoGeometry geo =
      RowStereoGeometry::Make(kf->frame.camera, motion, kf->rows, brightness);
  const StereoOptions& so = options.stereo;
  return ObserveWith(raw_image, T_f_kf, options, kf,
                     [&](float gx, float gy, int x, int y, float d_min, float d_max, float d_ref,
                         StereoObservation* obs, UpdateStats* st) {
                       int searches = 0;
                       const StereoStatus status =
                           SearchEpipolarRows(kf_image, gx, gy, raw_image, geo, x, y, d_min, d_max,
                                              d_ref, so, obs, &searches);
                       st->row_researches += searches - 1;
                       return status;
                     });
}

namespace {

UpdateStats Finish(UpdateStats st, const DepthOptions& options, Keyframe* kf) {
  if (st.skipped_no_baseline) return st;
  if (options.regularize.fill_holes) {
    FillHoles(kf->frame, options.regularize, options.stereo.min_gradient,
              options.fusion.blacklist_min, options.num_threads, &kf->depth);
  }
  Regularize(options.regularize, /*remove_occlusions=*/false, options.num_threads, &kf->depth);
  return st;
}

}  // namespace

UpdateStats UpdateDepth(const Frame& frame, const SE3& T_f_kf, const DepthOptions& options,
                        Keyframe* kf, const StereoBrightness& brightness) {
  return Finish(ObserveDepth(frame, T_f_kf, options, kf, brightness), options, kf);
}

UpdateStats UpdateDepthRows(const ImageF& raw_image, const RowMotion& motion,
                            const DepthOptions& options, Keyframe* kf,
                            const StereoBrightness& brightness) {
  return Finish(ObserveDepthRows(raw_image, motion, options, kf, brightness), options, kf);
}

}  // namespace rsslam::depth

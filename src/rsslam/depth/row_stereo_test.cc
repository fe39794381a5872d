// Stereo against a raw rolling-shutter frame (row_stereo.h) on the simulator's room: a keyframe
// with exact depth and a frame whose rows were rendered at the poses of a known constant
// velocity over the readout.
#include "rsslam/depth/row_stereo.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "rsslam/testing/depth_util.h"
#include "rsslam/depth/depth_update.h"
#include "rsslam/depth/propagate.h"
#include "rsslam/depth/stereo.h"
#include "rsslam/image/gradient.h"
#include "rsslam/geometry/so3.h"

namespace rsslam::depth {
namespace {

using testing::TestSequence;

constexpr int kW = 320, kH = 240;
constexpr int kFrame = 8;  // the frame's first-row pose is the slow path's pose at this view

// As depth_test.cc: exact poses and noise-free images.
DepthOptions ExactPoseOptions() {
  DepthOptions o;
  o.stereo.noise.sigma_line_px = 0.05f;
  o.stereo.noise.sigma_intensity = 1.0f;
  o.stereo.noise.var_subpixel_px2 = 0.01f;
  return o;
}

RollingShutterTiming Timing() {
  RollingShutterTiming t;
  t.readout_s = 0.03;  // the simulator's default readout
  return t;
}

class RowStereo : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    seq_ = new TestSequence(kW, kH);
    kf_view_ = new testing::RenderedView(seq_->View(0));
  }
  static void TearDownTestSuite() {
    delete kf_view_;
    delete seq_;
  }

  // The frame's motion in the keyframe's units from a velocity in metres (first-row camera
  // coordinates), and the frame rendered with it, row r at T_w_f [Exp(τ_r ω) | τ_r v].
  static RowMotion Motion(const Vec3& v_m_per_s, const Vec3& w_rad_per_s) {
    RowMotion m;
    m.T_kf_f = seq_->T_b_a(kFrame, 0).Inverse();
    m.velocity << v_m_per_s / seq_->unit_m(), w_rad_per_s;
    m.timing = Timing();
    return m;
  }
  static ImageF RenderRs(const Vec3& v_m_per_s, const Vec3& w_rad_per_s) {
    const SE3 T_w_f = seq_->T_w_c(kFrame);
    std::vector<SE3> rows;
    for (int r = 0; r < kH; ++r) {
      const double tau = Timing().RowTime(0.0, r, kH);
      rows.push_back(T_w_f * SE3(SO3::Exp(tau * w_rad_per_s), tau * v_m_per_s));
    }
    return seq_->RenderRows(rows);
  }
  static Keyframe ExactKeyframe() {
    Keyframe kf;
    kf.frame = kf_view_->frame;
    kf.depth.Reset(kW, kH);
    return kf;
  }
  static double TrueIdepth(int x, int y, const ImageF& z_depth) {
    const float z = z_depth(x, y);
    return z > 0 ? seq_->unit_m() / z : 0.0;
  }
  static double TrueIdepth(int x, int y) { return TrueIdepth(x, y, kf_view_->z_depth); }
  // Rows r of view k's pose T_w_c(k) [Exp(τ_r ω) | τ_r v] (velocity in metres).
  static std::vector<SE3> RowPoses(int k, const Vec3& v_m_per_s, const Vec3& w_rad_per_s) {
    std::vector<SE3> rows;
    for (int r = 0; r < kH; ++r) {
      const double tau = Timing().RowTime(0.0, r, kH);
      rows.push_back(seq_->T_w_c(k) * SE3(SO3::Exp(tau * w_rad_per_s), tau * v_m_per_s));
    }
    return rows;
  }
  // The same motion as a keyframe's (velocity in the sequence's units).
  static KeyframeRowMotion KeyframeMotion(const Vec3& v_m_per_s, const Vec3& w_rad_per_s) {
    KeyframeRowMotion m;
    m.velocity << v_m_per_s / seq_->unit_m(), w_rad_per_s;
    m.timing = Timing();
    return m;
  }

  struct Errors {
    int ok = 0, tried = 0;
    double median_signed = 0;  // relative inverse-depth error, (d − d_true) / d_true
    double median_abs = 0;
  };
  // Searches every candidate pixel with the exact inverse depth as prior (±20 %); `search` is
  // SearchEpipolar with some geometry.
  // `kf`: the keyframe's image and (per-row) z-depth (default: the global-shutter view 0).
  template <typename Search>
  static Errors Measure(const Search& search, const testing::RenderedView* kf = nullptr) {
    if (kf == nullptr) kf = kf_view_;
    const ImageF& kf_image = kf->frame.image(0);
    const auto TrueIdepth = [&](int x, int y) { return RowStereo::TrueIdepth(x, y, kf->z_depth); };
    const StereoOptions so = ExactPoseOptions().stereo;
    std::vector<double> rel, abs_rel;
    Errors e;
    for (int y = 4; y < kH - 4; ++y) {
      for (int x = 4; x < kW - 4; ++x) {
        const double d_true = TrueIdepth(x, y);
        if (!(d_true > 0)) continue;
        const float gx = 0.5f * (kf_image(x + 1, y) - kf_image(x - 1, y));
        const float gy = 0.5f * (kf_image(x, y + 1) - kf_image(x, y - 1));
        if (gx * gx + gy * gy < so.min_gradient * so.min_gradient) continue;
        // Away from depth discontinuities, where the true inverse depth of a pixel is ambiguous.
        bool edge = false;
        for (int dy = -2; dy <= 2 && !edge; ++dy)
          for (int dx = -2; dx <= 2; ++dx)
            if (std::abs(TrueIdepth(x + dx, y + dy) - d_true) > 0.05 * d_true) edge = true;
        if (edge) continue;
        ++e.tried;
        const float d = static_cast<float>(d_true);
        StereoObservation obs;
        if (search(kf_image, gx, gy, x, y, 0.8f * d, 1.2f * d, d, so, &obs) != StereoStatus::kOk) {
          continue;
        }
        ++e.ok;
        rel.push_back((obs.idepth - d_true) / d_true);
        abs_rel.push_back(std::abs(rel.back()));
      }
    }
    e.median_signed = testing::Percentile(rel, 0.5);
    e.median_abs = testing::Percentile(abs_rel, 0.5);
    return e;
  }
  // Measure with the single-pose search in `frame` (one geometry for every row).
  static Errors MeasureOnePose(const ImageF& frame, const StereoGeometry& geo) {
    return Measure([&](const ImageF& kf, float gx, float gy, int x, int y, float lo, float hi,
                       float ref, const StereoOptions& so, StereoObservation* obs) {
      return SearchEpipolar(kf, gx, gy, frame, geo, x, y, lo, hi, ref, so, obs);
    });
  }
  // Measure with the per-row search in the raw frame.
  static Errors MeasureRows(const ImageF& frame, const RowStereoGeometry& geo,
                            const testing::RenderedView* kf = nullptr) {
    return Measure(
        [&](const ImageF& kf_image, float gx, float gy, int x, int y, float lo, float hi, float ref,
            const StereoOptions& so, StereoObservation* obs) {
          return SearchEpipolarRows(kf_image, gx, gy, frame, geo, x, y, lo, hi, ref, so, obs,
                                    nullptr);
        },
        kf);
  }
  static void Print(const char* what, const Errors& e) {
    std::printf("%s: %d of %d matched, median error %.4f (signed %.4f)\n", what, e.ok, e.tried,
                e.median_abs, e.median_signed);
  }

  static TestSequence* seq_;
  static testing::RenderedView* kf_view_;
};
TestSequence* RowStereo::seq_ = nullptr;
testing::RenderedView* RowStereo::kf_view_ = nullptr;

// A hand-held motion faster than the slow path: 45 °/s about the vertical axis and 0.3 m/s
// sideways, a shift of ~7 px between the first and the last row at this resolution.
const Vec3 kV(0.3, 0.0, 0.05), kW_rad(0.1, 0.8, 0.05);

TEST_F(RowStereo, PerRowSearchRecoversDepthWhereOnePoseIsBiased) {
  const ImageF raw = RenderRs(kV, kW_rad);
  const RowMotion motion = Motion(kV, kW_rad);
  const RowStereoGeometry rows = RowStereoGeometry::Make(seq_->camera(), motion);
  const StereoGeometry first = StereoGeometry::Make(seq_->camera(), motion.T_kf_f.Inverse());
  // The best single pose: the middle row's.
  const StereoGeometry middle = rows.row(kH / 2);
  // Reference: the same first-row pose, all rows exposed at once.
  const ImageF gs = seq_->RenderRows(std::vector<SE3>(kH, seq_->T_w_c(kFrame)));

  const Errors e_gs = MeasureOnePose(gs, first);
  const Errors e_rows =
      Measure([&](const ImageF& kf, float gx, float gy, int x, int y, float lo, float hi, float ref,
                  const StereoOptions& so, StereoObservation* obs) {
        return SearchEpipolarRows(kf, gx, gy, raw, rows, x, y, lo, hi, ref, so, obs, nullptr);
      });
  const Errors e_first = MeasureOnePose(raw, first);
  const Errors e_middle = MeasureOnePose(raw, middle);
  Print("global shutter", e_gs);
  Print("rolling shutter, per row", e_rows);
  Print("rolling shutter, first-row pose", e_first);
  Print("rolling shutter, middle-row pose", e_middle);
  ASSERT_GT(e_gs.tried, 1000);
  // Per row: as accurate as the global-shutter frame, and as many matches.
  EXPECT_GT(e_rows.ok, 0.9 * e_gs.ok);
  EXPECT_LT(e_rows.median_abs, 1.5 * e_gs.median_abs + 0.002);
  EXPECT_LT(std::abs(e_rows.median_signed), 0.005);
  // One pose for every row: biased (or without matches) even with the best row.
  for (const Errors* e : {&e_first, &e_middle}) {
    EXPECT_TRUE(e->ok < 0.7 * e_gs.ok || e->median_abs > 3 * e_gs.median_abs + 0.01);
  }
}

TEST_F(RowStereo, RowOfIsTheRowOfTheProjection) {
  const RowMotion motion = Motion(kV, 3 * kW_rad);
  const RowStereoGeometry rows = RowStereoGeometry::Make(seq_->camera(), motion);
  int checked = 0;
  for (int y = 10; y < kH; y += 23) {
    for (int x = 10; x < kW; x += 31) {
      const double d = TrueIdepth(x, y);
      if (!(d > 0)) continue;
      const int r = rows.RowOf(x, y, static_cast<float>(d));
      // The row's own pose projects the point into that row (to half a row and the row's
      // rounding): the fixed point.
      const StereoGeometry& g = rows.row(r);
      const Eigen::Vector3f q = g.KRKinv * Eigen::Vector3f(x, y, 1) + static_cast<float>(d) * g.Kt;
      const float v = q.y() / q.z();
      if (v < 0 || v > kH - 1) continue;
      EXPECT_NEAR(v, r, 0.5f + 0.2f) << x << " " << y;
      ++checked;
    }
  }
  EXPECT_GT(checked, 50);
}

// Without motion over the readout every row has the first row's pose: the same estimates as the
// line search, bit for bit, through the whole update.
TEST_F(RowStereo, WithoutVelocityItIsTheGlobalShutterUpdate) {
  const RowMotion motion = Motion(Vec3::Zero(), Vec3::Zero());
  const ImageF gs = seq_->RenderRows(std::vector<SE3>(kH, seq_->T_w_c(kFrame)));
  const Frame frame = Frame::Build(1, 0.0, gs, seq_->camera(), 3);
  const DepthOptions o = ExactPoseOptions();
  Keyframe a = ExactKeyframe(), b = ExactKeyframe();
  const UpdateStats sa = UpdateDepth(frame, motion.T_kf_f.Inverse(), o, &a);
  const UpdateStats sb = UpdateDepthRows(gs, motion, o, &b);
  EXPECT_GT(sa.created, 1000);
  EXPECT_EQ(sa.created, sb.created);
  EXPECT_EQ(sb.row_researches, 0);
  EXPECT_EQ(a.depth.valid, b.depth.valid);
  EXPECT_EQ(a.depth.idepth, b.depth.idepth);
  EXPECT_EQ(a.depth.idepth_var, b.depth.idepth_var);
}

// A keyframe without depth (every pixel searched over the full range from the mean inverse
// depth, so the first row guessed is often wrong): the update through UpdateDepthRows creates
// estimates as accurate as from a global-shutter frame; the first-row pose does not.
TEST_F(RowStereo, UpdateOfAnEmptyKeyframeFromARawFrame) {
  const ImageF raw = RenderRs(kV, kW_rad);
  const RowMotion motion = Motion(kV, kW_rad);
  const ImageF gs = seq_->RenderRows(std::vector<SE3>(kH, seq_->T_w_c(kFrame)));
  const DepthOptions o = ExactPoseOptions();
  const SE3 T_f_kf = motion.T_kf_f.Inverse();
  Keyframe k_gs = ExactKeyframe(), k_rows = ExactKeyframe(), k_first = ExactKeyframe();
  ObserveDepth(Frame::Build(1, 0.0, gs, seq_->camera(), 3), T_f_kf, o, &k_gs);
  const UpdateStats st = ObserveDepthRows(raw, motion, o, &k_rows);
  ObserveDepth(Frame::Build(1, 0.0, raw, seq_->camera(), 3), T_f_kf, o, &k_first);
  const float min_g = o.stereo.min_gradient;
  const testing::Accuracy a_gs = testing::Evaluate(k_gs, kf_view_->z_depth, seq_->unit_m(), min_g);
  const testing::Accuracy a_rows =
      testing::Evaluate(k_rows, kf_view_->z_depth, seq_->unit_m(), min_g);
  const testing::Accuracy a_first =
      testing::Evaluate(k_first, kf_view_->z_depth, seq_->unit_m(), min_g);
  std::printf(
      "created: GS %d (median %.4f), rows %d (median %.4f, %d repeated searches), first "
      "row %d (median %.4f)\n",
      a_gs.valid, a_gs.median_rel, a_rows.valid, a_rows.median_rel, st.row_researches,
      a_first.valid, a_first.median_rel);
  EXPECT_GT(st.row_researches, 0);
  EXPECT_GT(a_rows.valid, 0.9 * a_gs.valid);
  EXPECT_LT(a_rows.median_rel, 1.3 * a_gs.median_rel + 0.003);
  EXPECT_TRUE(a_first.valid < 0.7 * a_gs.valid || a_first.median_rel > 2 * a_gs.median_rel + 0.01);
}

// A raw rolling-shutter keyframe (its rows rendered along a velocity, map/keyframe_rows.h) and a
// raw frame: with the pairs of row cameras (row_stereo.h) the search recovers the inverse depth
// of each keyframe row's camera about as well as the global-shutter pair; reading the keyframe
// as a global-shutter image (every row at its first row's pose) bends its rays and does not.
TEST_F(RowStereo, RawKeyframeSearchedFromItsRowCameras) {
  const Vec3 kf_v(-0.2, 0.05, 0.1), kf_w(0.2, -0.7, 0.1);  // the keyframe's own motion
  const testing::RenderedView raw_kf = seq_->ViewRows(0, RowPoses(0, kf_v, kf_w));
  const ImageF raw = RenderRs(kV, kW_rad);
  const RowMotion motion = Motion(kV, kW_rad);
  const RowStereoGeometry rows =
      RowStereoGeometry::Make(seq_->camera(), motion, KeyframeMotion(kf_v, kf_w));
  const RowStereoGeometry frame_rows_only = RowStereoGeometry::Make(seq_->camera(), motion);
  ASSERT_TRUE(rows.keyframe_moving());
  const ImageF gs = seq_->RenderRows(std::vector<SE3>(kH, seq_->T_w_c(kFrame)));
  const Errors e_gs =
      MeasureOnePose(gs, StereoGeometry::Make(seq_->camera(), motion.T_kf_f.Inverse()));
  const Errors e_raw = MeasureRows(raw, rows, &raw_kf);
  const Errors e_kf_as_gs = MeasureRows(raw, frame_rows_only, &raw_kf);
  Print("global-shutter keyframe and frame", e_gs);
  Print("raw keyframe and frame, row cameras", e_raw);
  Print("raw keyframe read as global shutter", e_kf_as_gs);
  ASSERT_GT(e_gs.tried, 1000);
  EXPECT_GT(e_raw.ok, 0.9 * e_gs.ok);
  EXPECT_LT(e_raw.median_abs, 1.5 * e_gs.median_abs + 0.002);
  EXPECT_LT(std::abs(e_raw.median_signed), 0.005);
  EXPECT_TRUE(e_kf_as_gs.ok < 0.7 * e_gs.ok || e_kf_as_gs.median_abs > 3 * e_gs.median_abs + 0.01);
  // The whole update of an empty raw keyframe (UpdateDepthRows reads Keyframe::rows).
  Keyframe k_raw, k_as_gs;
  k_raw.frame = k_as_gs.frame = raw_kf.frame;
  k_raw.depth.Reset(kW, kH);
  k_as_gs.depth.Reset(kW, kH);
  k_raw.rows = KeyframeMotion(kf_v, kf_w);
  const DepthOptions o = ExactPoseOptions();
  ObserveDepthRows(raw, motion, o, &k_raw);
  ObserveDepthRows(raw, motion, o, &k_as_gs);
  const float min_g = o.stereo.min_gradient;
  const testing::Accuracy a_raw = testing::Evaluate(k_raw, raw_kf.z_depth, seq_->unit_m(), min_g);
  const testing::Accuracy a_as_gs =
      testing::Evaluate(k_as_gs, raw_kf.z_depth, seq_->unit_m(), min_g);
  std::printf("update of an empty raw keyframe: row cameras %d (median %.4f), as GS %d (%.4f)\n",
              a_raw.valid, a_raw.median_rel, a_as_gs.valid, a_as_gs.median_rel);
  EXPECT_GT(a_raw.valid, 1000);
  EXPECT_TRUE(a_as_gs.valid < 0.7 * a_raw.valid ||
              a_as_gs.median_rel > 2 * a_raw.median_rel + 0.01);
}

// Propagation between raw keyframes (propagate.h): the old keyframe's exact depth, each pixel
// from its row camera, lands where the new raw keyframe's row cameras see it, with their inverse
// depth, about as accurately as between global-shutter keyframes; read as global-shutter
// images the two readouts' motions misplace the points.
TEST_F(RowStereo, PropagationBetweenRawKeyframes) {
  const Vec3 a_v(-0.2, 0.05, 0.1), a_w(0.2, -0.7, 0.1);
  const testing::RenderedView a_view = seq_->ViewRows(0, RowPoses(0, a_v, a_w));
  const testing::RenderedView b_view = seq_->ViewRows(kFrame, RowPoses(kFrame, kV, kW_rad));
  const testing::RenderedView b_gs = seq_->View(kFrame);
  const SE3 T_b_a = seq_->T_b_a(kFrame, 0);
  const PropagateOptions po;
  // Every textured pixel of the old keyframe with its exact inverse depth.
  auto exact = [&](const testing::RenderedView& v) {
    Keyframe kf;
    kf.frame = v.frame;
    kf.depth.Reset(kW, kH);
    for (int y = 2; y < kH - 2; ++y) {
      for (int x = 2; x < kW - 2; ++x) {
        const double d = TrueIdepth(x, y, v.z_depth);
        if (!(d > 0) || GradientNorm2At(v.frame.image(0), x, y) < 25.0f) continue;
        const int i = kf.depth.index(x, y);
        kf.depth.valid[i] = 1;
        kf.depth.idepth[i] = kf.depth.idepth_smoothed[i] = static_cast<float>(d);
        kf.depth.idepth_var[i] = 1e-4f;
        kf.depth.validity[i] = 20;
      }
    }
    return kf;
  };
  auto propagate = [&](const Keyframe& old_kf, const testing::RenderedView& to,
                       const KeyframeRowMotion& to_rows) {
    Keyframe kf;
    kf.frame = to.frame;
    kf.rows = to_rows;
    PropagateDepth(old_kf, T_b_a, po, &kf);
    return testing::Evaluate(kf, to.z_depth, seq_->unit_m(), 0.0f);
  };
  Keyframe a_raw = exact(a_view);
  a_raw.rows = KeyframeMotion(a_v, a_w);
  const Keyframe a_as_gs = exact(a_view);
  const testing::Accuracy e_gs = propagate(exact(*kf_view_), b_gs, {});
  const testing::Accuracy e_raw = propagate(a_raw, b_view, KeyframeMotion(kV, kW_rad));
  const testing::Accuracy e_as_gs = propagate(a_as_gs, b_view, {});
  std::printf(
      "propagated: GS %d (median %.4f, p95 %.4f), raw with row cameras %d (%.4f, %.4f), raw "
      "as GS %d (%.4f, %.4f)\n",
      e_gs.valid, e_gs.median_rel, e_gs.p95_rel, e_raw.valid, e_raw.median_rel, e_raw.p95_rel,
      e_as_gs.valid, e_as_gs.median_rel, e_as_gs.p95_rel);
  ASSERT_GT(e_gs.valid, 1000);
  EXPECT_GT(e_raw.valid, 0.9 * e_gs.valid);
  EXPECT_LT(e_raw.median_rel, 1.5 * e_gs.median_rel + 0.002);
  EXPECT_LT(e_raw.p95_rel, 1.5 * e_gs.p95_rel + 0.01);
  EXPECT_TRUE(e_as_gs.valid < 0.8 * e_raw.valid || e_as_gs.p95_rel > 2 * e_raw.p95_rel + 0.01);
}

}  // namespace
}  // namespace rsslam::depth

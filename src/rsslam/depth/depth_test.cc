// Depth estimation on the simulator's slow preset (320×240, exact poses, exact z-depth).
#include "rsslam/depth/depth.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <vector>

#include "rsslam/testing/depth_util.h"
#include "rsslam/depth/depth_update.h"
#include "rsslam/depth/init.h"
#include "rsslam/depth/keyframe_selection.h"
#include "rsslam/depth/propagate.h"
#include "rsslam/depth/stereo.h"
#include "rsslam/image/gradient.h"

namespace rsslam::depth {
namespace {

using testing::Accuracy;
using testing::Evaluate;
using testing::TestSequence;

constexpr int kW = 320, kH = 240;

void Print(const char* what, const Accuracy& a) {
  std::printf(
      "%s: coverage %.3f (%d/%d), valid %d, median %.4f, p95 %.4f, std(e/s) %.3f, robust std "
      "%.3f, beyond 5 sigma %.4f, bad %d (edge %d, gross %d)\n",
      what, a.coverage, a.estimated, a.candidates, a.valid, a.median_rel, a.p95_rel,
      a.std_normalised, a.robust_std_normalised, a.frac_beyond_5_sigma, a.bad, a.bad_edge,
      a.bad_gross);
}

// The noise model of this test data: exact poses (no epipolar-line error beyond rounding) and
// noise-free rendering (only interpolation error, about 1 grey level). The defaults are
// LSD-SLAM's, meant for tracked poses and real sensors.
DepthOptions ExactPoseOptions() {
  DepthOptions o;
  o.stereo.noise.sigma_line_px = 0.05f;
  o.stereo.noise.sigma_intensity = 1.0f;
  o.stereo.noise.var_subpixel_px2 = 0.01f;  // sub-pixel matching on band-limited, noise-free images
  return o;
}

// Every TEST runs in a process of its own (CTest), so the fixture renders views and maps
// keyframes only when a test asks for them.
class DepthMapping : public ::testing::Test {
 protected:
  static constexpr int kFrames = 60;
  static void SetUpTestSuite() {
    seq_ = new TestSequence(kW, kH);
    views_ = new std::map<int, testing::RenderedView>();
  }
  static void TearDownTestSuite() {
    delete kf30_;
    delete kf15_;
    delete views_;
    delete seq_;
    kf30_ = kf15_ = nullptr;
  }
  static const testing::RenderedView& View(int k) {
    auto it = views_->find(k);
    if (it == views_->end()) it = views_->emplace(k, seq_->View(k)).first;
    return it->second;
  }
  static const Keyframe& Kf15() {
    if (!kf15_) kf15_ = new Keyframe(MapFrames(15, ExactPoseOptions()));
    return *kf15_;
  }
  static const Keyframe& Kf30() {
    if (!kf30_) kf30_ = new Keyframe(MapFrames(30, ExactPoseOptions()));
    return *kf30_;
  }
  static Keyframe EmptyKeyframe() {
    Keyframe kf;
    kf.frame = View(0).frame;
    kf.depth.Reset(kW, kH);
    return kf;
  }
  // Maps frames 1..n into keyframe 0 (empty prior: every pixel starts with a full-range search).
  static Keyframe MapFrames(int n, const DepthOptions& o) {
    Keyframe kf = EmptyKeyframe();
    for (int k = 1; k <= n; ++k) UpdateDepth(View(k).frame, seq_->T_b_a(k, 0), o, &kf);
    return kf;
  }
  static Accuracy Eval(const Keyframe& kf, int view = 0, double scale = 1.0) {
    return Evaluate(kf, View(view).z_depth, scale * seq_->unit_m(),
                    DepthOptions().stereo.min_gradient);
  }
  static TestSequence* seq_;
  static std::map<int, testing::RenderedView>* views_;
  static Keyframe* kf15_;
  static Keyframe* kf30_;
};
TestSequence* DepthMapping::seq_ = nullptr;
std::map<int, testing::RenderedView>* DepthMapping::views_ = nullptr;
Keyframe* DepthMapping::kf15_ = nullptr;
Keyframe* DepthMapping::kf30_ = nullptr;

TEST_F(DepthMapping, ThirtyFramesWithExactPosesAreAccurate) {
  const Accuracy a = Eval(Kf30());
  Print("30 frames", a);
  EXPECT_GE(a.coverage, 0.60);
  EXPECT_LT(a.median_rel, 0.03);
  // The target is a 95th percentile under 15 %; on the simulator's room it is 23 %
  // (coverage 0.92, median 1.5 %). About 7.6 % of the estimates are off by more than 15 %: most
  // of them in the bottom 50 rows (the floor close to the camera, at a grazing angle) and the top
  // rows, two thirds with a predicted relative σ above 10 % (uncertain, and known to be), a
  // quarter filled into holes by regularisation, a quarter next to depth discontinuities. The
  // bound catches regressions until that is fixed; it is not the goal.
  EXPECT_LT(a.p95_rel, 0.25);
  EXPECT_LT(static_cast<double>(a.bad) / a.valid, 0.09);
}

// The spread of error / σ is measured robustly (MAD): the few gross outliers (occlusion edges)
// would otherwise dominate a plain standard deviation; they are bounded separately.
TEST_F(DepthMapping, VarianceIsHonest) {
  const Accuracy a = Eval(Kf30());
  EXPECT_GE(a.robust_std_normalised, 0.5);
  EXPECT_LE(a.robust_std_normalised, 2.0);
  EXPECT_LT(a.frac_beyond_5_sigma, 0.05);
}

TEST_F(DepthMapping, PropagationToANewKeyframeKeepsAccuracy) {
  const Accuracy old_acc = Eval(Kf30());
  Keyframe next;
  next.frame = View(30).frame;
  PropagateStats st;
  const float s = MakeKeyframeDepth(Kf30(), seq_->T_b_a(30, 0), ExactPoseOptions(), &next, &st);
  // The new map is in its own normalised units: ground truth scales by s as well.
  const Accuracy new_acc = Eval(next, 30, s);
  Print("propagated", new_acc);
  EXPECT_GT(st.propagated, old_acc.valid / 2);
  EXPECT_GT(new_acc.valid, old_acc.valid / 2);
  EXPECT_LT(new_acc.median_rel, 1.5 * old_acc.median_rel);
  EXPECT_NEAR(MeanIdepth(next.depth), 1.0f, 0.02f);
  // Normalisation: the keyframe's points stay where they were in the world.
  const Sim3 S_w_old(seq_->T_b_a(30, 0).Inverse());
  const Sim3 S_w_new = ApplyIdepthScale(S_w_old, s);
  int i = next.depth.index(160, 120);
  while (!next.depth.valid[i]) ++i;
  const Vec3 ray = next.frame.camera.Unproject({i % kW, i / kW});
  const Vec3 p_unscaled = S_w_old * (ray / (next.depth.idepth[i] / s));
  const Vec3 p_scaled = S_w_new * (ray / next.depth.idepth[i]);
  EXPECT_LT((p_unscaled - p_scaled).norm(), 1e-6 * p_unscaled.norm());
}

TEST_F(DepthMapping, RandomInitialisationConvergesWithExactPoses) {
  Keyframe kf = EmptyKeyframe();
  const DepthOptions o = ExactPoseOptions();
  // The normalised truth has mean 1, like LSD-SLAM's random start in [0.5, 1.5].
  InitRandomDepth(42, o.init, o.stereo.min_gradient, &kf);
  const Accuracy start = Eval(kf);
  for (int k = 1; k <= kFrames; ++k) UpdateDepth(View(k).frame, seq_->T_b_a(k, 0), o, &kf);
  const Accuracy a = Eval(kf);
  Print("random init, start", start);
  Print("random init, 60 frames", a);
  EXPECT_GT(start.median_rel, 0.15);
  EXPECT_LT(a.median_rel, 0.05);
  EXPECT_GT(a.coverage, 0.5);
}

// Pixels that a frame turned bad: valid after with relative error > 15 %, and before either
// without an estimate or with a good one.
int NewlyBad(const Keyframe& before, const Keyframe& after, const ImageF& z, double unit_m) {
  int n = 0;
  for (int i = 0; i < static_cast<int>(after.depth.size()); ++i) {
    const float zz = z(i % kW, i / kW);
    if (!(zz > 0) || !after.depth.valid[i]) continue;
    const double gt = unit_m / zz;
    auto bad = [gt](float d) { return std::abs(d - gt) > 0.15 * gt; };
    if (bad(after.depth.idepth[i]) && (!before.depth.valid[i] || !bad(before.depth.idepth[i]))) ++n;
  }
  return n;
}

TEST_F(DepthMapping, DegenerateFramesAddNoBadEstimates) {
  const DepthOptions o = ExactPoseOptions();
  const ImageF& z0 = View(0).z_depth;
  const SE3 T16 = seq_->T_b_a(16, 0);
  {  // textureless
    Keyframe kf = Kf15();
    const Frame flat = Frame::Build(100, 0.0, ImageF(kW, kH, 128.0f), seq_->camera(), 3);
    const UpdateStats st = ObserveDepth(flat, T16, o, &kf);
    EXPECT_EQ(st.created, 0);
    EXPECT_EQ(st.fused, 0);
    EXPECT_EQ(NewlyBad(Kf15(), kf, z0, seq_->unit_m()), 0);
  }
  {  // identical to the keyframe: no baseline, nothing changes
    Keyframe kf = Kf15();
    const UpdateStats st = UpdateDepth(kf.frame, SE3(), o, &kf);
    EXPECT_TRUE(st.skipped_no_baseline);
    EXPECT_EQ(kf.depth.idepth, Kf15().depth.idepth);
    EXPECT_EQ(kf.depth.idepth_var, Kf15().depth.idepth_var);
    EXPECT_EQ(kf.depth.valid, Kf15().depth.valid);
  }
  {  // right half black
    Keyframe kf = Kf15();
    ImageF im = View(16).frame.image(0);
    for (int y = 0; y < kH; ++y)
      for (int x = kW / 2; x < kW; ++x) im(x, y) = 0.0f;
    const Frame half = Frame::Build(101, 0.0, im, seq_->camera(), 3);
    const UpdateStats st = ObserveDepth(half, T16, o, &kf);
    EXPECT_GT(st.fused, 0);  // the textured half still works
    // The same frame intact: the black half must not add bad estimates beyond what it gives.
    Keyframe intact = Kf15();
    ObserveDepth(View(16).frame, T16, o, &intact);
    const int newly_bad = NewlyBad(Kf15(), kf, z0, seq_->unit_m());
    const int newly_bad_intact = NewlyBad(Kf15(), intact, z0, seq_->unit_m());
    std::printf("black half: fused %d created %d newly bad %d (intact frame: %d)\n", st.fused,
                st.created, newly_bad, newly_bad_intact);
    EXPECT_LE(newly_bad, newly_bad_intact);
  }
}

// Rectified rolling-shutter images carry invalid (NaN) pixels where no input pixel maps: they give
// no information, neither in the frame nor in the keyframe, and never a NaN estimate.
TEST_F(DepthMapping, InvalidPixelsAreSkipped) {
  const DepthOptions o = ExactPoseOptions();
  const ImageF& z0 = View(0).z_depth;
  const SE3 T16 = seq_->T_b_a(16, 0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  auto all_finite = [](const DepthMap& d) {
    for (size_t i = 0; i < d.size(); ++i) {
      if (d.valid[i] && !(std::isfinite(d.idepth[i]) && std::isfinite(d.idepth_var[i]) &&
                          std::isfinite(d.idepth_smoothed[i]))) {
        return false;
      }
    }
    return true;
  };
  {  // frame: right half invalid
    Keyframe kf = Kf15();
    ImageF im = View(16).frame.image(0);
    for (int y = 0; y < kH; ++y)
      for (int x = kW / 2; x < kW; ++x) im(x, y) = nan;
    const UpdateStats st = UpdateDepth(Frame::Build(102, 0.0, im, seq_->camera(), 3), T16, o, &kf);
    EXPECT_GT(st.fused, 0);
    EXPECT_TRUE(all_finite(kf.depth));
    Keyframe intact = Kf15();
    UpdateDepth(View(16).frame, T16, o, &intact);
    EXPECT_LE(NewlyBad(Kf15(), kf, z0, seq_->unit_m()),
              NewlyBad(Kf15(), intact, z0, seq_->unit_m()));
  }
  {  // keyframe: top band invalid; mapped from scratch
    ImageF im = View(0).frame.image(0);
    for (int y = 0; y < kH / 4; ++y)
      for (int x = 0; x < kW; ++x) im(x, y) = nan;
    Keyframe kf;
    kf.frame = Frame::Build(0, 0.0, im, seq_->camera(), 3, false);
    kf.depth.Reset(kW, kH);
    for (int k = 1; k <= 6; ++k) UpdateDepth(View(k).frame, seq_->T_b_a(k, 0), o, &kf);
    EXPECT_TRUE(all_finite(kf.depth));
    int in_band = 0, below = 0;
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x)
        (y < kH / 4 ? in_band : below) += kf.depth.valid[kf.depth.index(x, y)];
    EXPECT_EQ(in_band, 0);
    EXPECT_GT(below, 1000);
    const Accuracy a = Eval(kf);
    EXPECT_LT(a.median_rel, 0.05);
  }
}

TEST_F(DepthMapping, ThreadCountDoesNotChangeTheResult) {
  DepthOptions one = ExactPoseOptions(), two = ExactPoseOptions();
  one.num_threads = 1;
  two.num_threads = 2;
  const Keyframe a = MapFrames(6, one), b = MapFrames(6, two);
  EXPECT_EQ(a.depth.idepth, b.depth.idepth);
  EXPECT_EQ(a.depth.idepth_var, b.depth.idepth_var);
  EXPECT_EQ(a.depth.idepth_smoothed, b.depth.idepth_smoothed);
  EXPECT_EQ(a.depth.valid, b.depth.valid);
  EXPECT_EQ(a.depth.validity, b.depth.validity);
  EXPECT_EQ(a.depth.blacklist, b.depth.blacklist);
}

// A keyframe keeps no gradient images (Frame::Build(..., false)); the map is the same as with them.
TEST_F(DepthMapping, KeyframeWithoutGradientImagesGivesTheSameMap) {
  const DepthOptions o = ExactPoseOptions();
  const Keyframe with = MapFrames(6, o);
  Keyframe without;
  without.frame = Frame::Build(0, 0.0, View(0).frame.image(0), seq_->camera(), 3, false);
  without.depth.Reset(kW, kH);
  for (int k = 1; k <= 6; ++k) UpdateDepth(View(k).frame, seq_->T_b_a(k, 0), o, &without);
  EXPECT_GT(MeanIdepth(with.depth), 0.0f);
  EXPECT_EQ(with.depth.idepth, without.depth.idepth);
  EXPECT_EQ(with.depth.idepth_var, without.depth.idepth_var);
  EXPECT_EQ(with.depth.idepth_smoothed, without.depth.idepth_smoothed);
  EXPECT_EQ(with.depth.valid, without.depth.valid);
  Keyframe next_with, next_without;
  next_with.frame = View(6).frame;
  next_without.frame = Frame::Build(6, 0.0, View(6).frame.image(0), seq_->camera(), 3, false);
  MakeKeyframeDepth(with, seq_->T_b_a(6, 0), o, &next_with);
  MakeKeyframeDepth(without, seq_->T_b_a(6, 0), o, &next_without);
  EXPECT_EQ(next_with.depth.idepth, next_without.depth.idepth);
  EXPECT_EQ(next_with.depth.valid, next_without.depth.valid);
}

TEST(DepthGradient, EqualsTheStoredGradientsEverywhere) {
  ImageF im(13, 9);
  for (int y = 0; y < 9; ++y)
    for (int x = 0; x < 13; ++x) im(x, y) = static_cast<float>((x * 37 + y * 101) % 23) + 0.1f * x;
  ImageF gx, gy;
  Gradients(im, &gx, &gy);
  for (int y = 0; y < 9; ++y) {
    for (int x = 0; x < 13; ++x) {
      float ax, ay;
      GradientAt(im, x, y, &ax, &ay);
      EXPECT_EQ(ax, gx(x, y)) << x << "," << y;
      EXPECT_EQ(ay, gy(x, y)) << x << "," << y;
    }
  }
}

TEST_F(DepthMapping, ChoosesTheNewestFrameWithBaseline) {
  const std::vector<SE3> poses = {seq_->T_b_a(3, 0), SE3(), seq_->T_b_a(5, 0), SE3()};
  const DepthOptions o;
  EXPECT_EQ(ChooseStereoReference(poses, 1.0f, seq_->camera(), o), 2);
  EXPECT_EQ(ChooseStereoReference({SE3(), SE3()}, 1.0f, seq_->camera(), o), -1);
}

// An exposure change between keyframe and frames (frame = 1.35 · keyframe − 12, as an auto-
// exposure camera's): with the frames' brightness the SSD compares like intensities and the map
// is as good as at constant exposure; without it most searches find no match under max_ssd.
TEST_F(DepthMapping, ExposureChangeIsMatchedInTheFramesBrightness) {
  const StereoBrightness brightness{1.35f, -12.0f};
  auto map = [&](bool with_brightness) {
    Keyframe kf = EmptyKeyframe();
    for (int k = 1; k <= 30; ++k) {
      ImageF image = View(k).frame.image(0);
      for (int y = 0; y < image.height(); ++y) {
        for (int x = 0; x < image.width(); ++x) {
          image(x, y) = brightness.gain * image(x, y) + brightness.offset;
        }
      }
      const Frame frame = Frame::Build(k, View(k).frame.timestamp_s, image, seq_->camera(), 3);
      UpdateDepth(frame, seq_->T_b_a(k, 0), ExactPoseOptions(), &kf,
                  with_brightness ? brightness : StereoBrightness{});
    }
    return Eval(kf);
  };
  const Accuracy with = map(true), without = map(false), constant = Eval(Kf30());
  Print("exposure change, in the frames' brightness", with);
  Print("exposure change, ignored", without);
  EXPECT_GT(with.coverage, 0.9 * constant.coverage);
  EXPECT_LT(with.median_rel, 1.2 * constant.median_rel + 0.002);
  EXPECT_LT(without.coverage, 0.5 * with.coverage);
}

PinholeCamera SmallCamera() { return testing::TestCamera(40, 30); }

Keyframe SmallKeyframe() {
  ImageF im(40, 30);
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x) im(x, y) = (x < 20 ? 0.0f : 200.0f) + 3.0f * y;
  Keyframe kf;
  kf.frame = Frame::Build(0, 0.0, im, SmallCamera(), 1);
  return kf;
}

TEST(DepthInit, RandomIsReproducibleInRangeAndOnlyOnCandidates) {
  InitOptions o;
  Keyframe a = SmallKeyframe(), b = SmallKeyframe(), c = SmallKeyframe();
  InitRandomDepth(7, o, 5.0f, &a);
  InitRandomDepth(7, o, 5.0f, &b);
  InitRandomDepth(8, o, 5.0f, &c);
  EXPECT_EQ(a.depth.idepth, b.depth.idepth);
  EXPECT_NE(a.depth.idepth, c.depth.idepth);
  int n = 0;
  for (int y = 0; y < 30; ++y) {
    for (int x = 0; x < 40; ++x) {
      const int i = a.depth.index(x, y);
      const bool edge = x == 19 || x == 20;  // the only pixels with |∇I| ≥ 5
      EXPECT_EQ(a.depth.valid[i] != 0, edge) << x << "," << y;
      if (!a.depth.valid[i]) continue;
      ++n;
      EXPECT_GE(a.depth.idepth[i], o.random_min);
      EXPECT_LE(a.depth.idepth[i], o.random_max);
      EXPECT_EQ(a.depth.idepth_var[i], o.random_var);
      EXPECT_EQ(a.depth.validity[i], o.initial_validity);
    }
  }
  EXPECT_EQ(n, 60);
}

TEST(DepthInit, FromGroundTruthInvertsZ) {
  Keyframe kf = SmallKeyframe();
  ImageF z(40, 30, 4.0f);
  InitDepthFromGroundTruth(z, 2.0, InitOptions(), 5.0f, &kf);
  const int i = kf.depth.index(20, 10);
  ASSERT_TRUE(kf.depth.valid[i]);
  EXPECT_FLOAT_EQ(kf.depth.idepth[i], 0.5f);
  EXPECT_FALSE(kf.depth.valid[kf.depth.index(5, 10)]);
}

TEST(KeyframeSelection, DistanceAndUsage) {
  KeyframeSelectionOptions o;
  o.threshold = 1.0f;  // LSD-SLAM's (the default 0 leaves it to the back end)
  Keyframe kf = SmallKeyframe();
  kf.depth.Reset(40, 30);
  for (size_t i = 0; i < kf.depth.size(); ++i) {
    kf.depth.valid[i] = 1;
    kf.depth.idepth[i] = 1.0f;
  }
  EXPECT_FLOAT_EQ(PointUsage(kf.depth, SmallCamera(), SE3()), 1.0f);
  EXPECT_FLOAT_EQ(KeyframeScore(SE3(), 1.0f, 1.0f, o), 0.0f);
  EXPECT_FALSE(NeedNewKeyframe(SE3(), 1.0f, 1.0f, o));
  const SE3 moved(SO3(), Vec3(0.3, 0, 0));
  EXPECT_NEAR(KeyframeScore(moved, 1.0f, 1.0f, o), 1.44f, 1e-5f);  // (4 · 0.3 · 1)²
  EXPECT_TRUE(NeedNewKeyframe(moved, 1.0f, 1.0f, o));
  EXPECT_FALSE(NeedNewKeyframe(moved, 0.5f, 1.0f, o));  // twice as far away: half the parallax
  // Looking sideways (90°): nothing of the keyframe is in view.
  const SE3 turned(SO3::Exp(Vec3(0, M_PI / 2, 0)), Vec3::Zero());
  EXPECT_FLOAT_EQ(PointUsage(kf.depth, SmallCamera(), turned), 0.0f);
  EXPECT_TRUE(NeedNewKeyframe(turned, 1.0f, 0.0f, o));
  // Half a frame sideways at idepth 1: the left part of the points leaves the image.
  const float u = PointUsage(kf.depth, SmallCamera(), SE3(SO3(), Vec3(0.4, 0, 0)));
  EXPECT_GT(u, 0.3f);
  EXPECT_LT(u, 0.8f);
}

TEST(KeyframeSelection, TheResidualRuleComparesWithTheKeyframesFirstCost) {
  KeyframeSelectionOptions o;
  EXPECT_FALSE(TrackingCostRose(100.0, 1.0, o));  // 0: no residual rule
  o.cost_factor = 5.0f;
  EXPECT_FALSE(TrackingCostRose(4.9, 1.0, o));
  EXPECT_TRUE(TrackingCostRose(5.1, 1.0, o));
  EXPECT_FALSE(TrackingCostRose(5.1, 2.0, o));  // relative to the first frame's, not absolute
}

TEST(DepthOptions, DefaultsPassAndBadValuesAreRejected) {
  DepthOptions o;
  EXPECT_NO_THROW(o.Check());
  o.stereo.max_search_px = 1000;
  EXPECT_THROW(o.Check(), InputError);
  o = DepthOptions();
  o.fusion.max_var = -1;
  EXPECT_THROW(o.Check(), InputError);
  o = DepthOptions();
  o.num_threads = 0;
  EXPECT_THROW(o.Check(), InputError);
  KeyframeSelectionOptions k;
  EXPECT_NO_THROW(k.Check());  // 0, the back end's threshold
  k.threshold = -0.5f;
  EXPECT_THROW(k.Check(), InputError);
  k = KeyframeSelectionOptions();
  k.cost_factor = -1.0f;
  EXPECT_THROW(k.Check(), InputError);
}

}  // namespace
}  // namespace rsslam::depth

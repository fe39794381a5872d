#include "rsslam/tracking/sim3_tracker.h"

#include <Eigen/Cholesky>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
// The 8-lane kernel is compiled for AVX2 + FMA and picked at run time (as SE3Tracker's), so the
// build needs no extra flags and the binary still runs on any x86-64.
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define RSSLAM_SIM3_AVX2 1
#include <immintrin.h>
#else
#define RSSLAM_SIM3_AVX2 0
#endif
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

#include "rsslam/tracking/levenberg_marquardt.h"
#include "rsslam/tracking/point_kernel_inputs.h"
#include "rsslam/util/error.h"

namespace rsslam {

void Sim3Tracker::Options::Check() const {
  CheckOptionRanges(*this);
  schedule.Check();
}

Sim3Tracker::Sim3Tracker() : Sim3Tracker(Options()) {}
Sim3Tracker::Sim3Tracker(const Options& options) : options_(options) { options_.Check(); }

namespace {

// Everything one evaluation of a level reads, in float.
struct Sim3KernelInputs : PointKernelInputs {
  const float* depth;    // current depth (D or NaN, V) per pixel
  float sR[3][3], t[3];  // S_cur_ref
  float a, b;            // fixed affine brightness
};

// Double sums of one evaluation; h is the upper triangle of H, row-major.
struct Sim3KernelSums {
  double h[28] = {}, g[7] = {};
  double cost = 0;
  int photometric = 0, depth = 0, good = 0;
};

namespace baseline {
#define RSSLAM_SIM3_LANES 4
#include "rsslam/tracking/sim3_kernel.inc"
#undef RSSLAM_SIM3_LANES
}  // namespace baseline

#if RSSLAM_SIM3_AVX2
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2,fma"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2,fma")
#endif
namespace avx2 {
#define RSSLAM_SIM3_LANES 8
#include "rsslam/tracking/sim3_kernel.inc"
#undef RSSLAM_SIM3_LANES
}  // namespace avx2
#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif
#endif  // RSSLAM_SIM3_AVX2

}  // namespace

// (D, V) per pixel of a depth level for the kernel's bilinear cells: D is NaN where the pixel
// holds no estimate the trackers can use (UsableIdepth).
AlignedFloats Sim3Tracker::DepthSamples(const DepthMap& depth) {
  AlignedFloats out(2 * depth.size());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (size_t i = 0; i < depth.size(); ++i) {
    const bool usable = UsableIdepth(depth, static_cast<int>(i));
    out[2 * i] = usable ? depth.idepth[i] : nan;
    out[2 * i + 1] = usable ? depth.idepth_var[i] : 0.0f;
  }
  return out;
}

Sim3Tracker::NormalEquations Sim3Tracker::Evaluate(const TrackingReferenceLevel& ref,
                                                   const TrackingFrameLevel& cur,
                                                   const DepthMap& cur_depth,
                                                   const Sim3& S_cur_ref) const {
  RSSLAM_CHECK(cur_depth.width == cur.width && cur_depth.height == cur.height);
  return Evaluate(ref, cur, DepthSamples(cur_depth), S_cur_ref);
}

Sim3Tracker::NormalEquations Sim3Tracker::Evaluate(const TrackingReferenceLevel& ref,
                                                   const TrackingFrameLevel& cur,
                                                   const AlignedFloats& depth_samples,
                                                   const Sim3& S_cur_ref) const {
  const Options& o = options_;
  RSSLAM_CHECK(!cur.empty());
  RSSLAM_CHECK(depth_samples.size() == 2 * static_cast<size_t>(cur.width) * cur.height);
  Sim3KernelInputs in;
  SetPointKernelInputs(ref, cur, o, &in);
  in.depth = depth_samples.data();
  ToFloatWarp(S_cur_ref.scale() * S_cur_ref.rotationMatrix(), S_cur_ref.translation(), in.sR, in.t);
  in.a = static_cast<float>(o.affine.a);
  in.b = static_cast<float>(o.affine.b);

  Sim3KernelSums s;
#if RSSLAM_SIM3_AVX2
  if (o.allow_avx2 && SE3Tracker::Avx2KernelAvailable()) {
    avx2::RunSim3Kernel(in, &s);
  } else {
    baseline::RunSim3Kernel(in, &s);
  }
#else
  baseline::RunSim3Kernel(in, &s);
#endif
  NormalEquations ne;
  int m = 0;
  for (int p = 0; p < 7; ++p) {
    ne.g(p) = s.g[p];
    for (int q = p; q < 7; ++q) {
      ne.H(p, q) = ne.H(q, p) = s.h[m];
      ++m;
    }
  }
  ne.cost_sum = s.cost;
  ne.photometric = s.photometric;
  ne.depth = s.depth;
  ne.good = s.good;
  return ne;
}

namespace {

// Sim3Tracker's parameters for the shared Levenberg–Marquardt driver (levenberg_marquardt.h):
// θ = δ ∈ sim(3) of S_cur_ref, left perturbation; residuals of both kinds count alike.
class Sim3Problem {
 public:
  static constexpr int kMaxDim = 7;
  struct Counts {
    int num_residuals = 0, good = 0, bad = 0;  // both kinds; good and bad: photometric
  };
  // Per level, the residuals of its final estimate (Sim3TrackingLevelStats).
  struct LevelCounts {
    int photometric = 0, depth = 0;
  };

  Sim3Problem(const Sim3Tracker& tracker, const TrackingReference& reference,
              const TrackingFrame& image, const DepthPyramid& depth, const Sim3& S_cur_ref)
      : tracker_(tracker), reference_(reference), image_(image), depth_(depth), S_(S_cur_ref) {}

  int Dim() const { return 7; }
  bool StartLevel(int lvl) {
    lvl_ = lvl;
    depth_samples_ = Sim3Tracker::DepthSamples(depth_.levels[lvl]);
    ne_ = Evaluate(S_);
    level_counts_.emplace_back();
    Count();
    return !TooFew(ne_);
  }
  template <class M, class V>
  void System(M* A, V* b) const {
    *A = ne_.H;
    *b = -ne_.g;
  }
  double CostSum() const { return ne_.cost_sum; }
  double DataCost() const { return ne_.cost_sum / std::max(1, counts_.num_residuals); }
  const Counts& current() const { return counts_; }
  template <class V>
  double TryStep(const V& delta) {
    S_new_ = Sim3::Exp(Vec7(delta)) * S_;
    ne_new_ = Evaluate(S_new_);
    return TooFew(ne_new_) ? INFINITY
                           : ne_new_.cost_sum / std::max(1, ne_new_.photometric + ne_new_.depth);
  }
  template <class V>
  double StepSizeSq(const V& delta) const {
    return delta.squaredNorm();
  }
  void AcceptStep() {
    S_ = S_new_;
    ne_ = ne_new_;
    Count();
  }

  const Sim3& S_cur_ref() const { return S_; }
  const Sim3Tracker::NormalEquations& normal_equations() const { return ne_; }
  const std::vector<LevelCounts>& level_counts() const { return level_counts_; }

 private:
  Sim3Tracker::NormalEquations Evaluate(const Sim3& S) const {
    return tracker_.Evaluate(reference_.level(lvl_), image_.level(lvl_), depth_samples_, S);
  }
  bool TooFew(const Sim3Tracker::NormalEquations& ne) const {
    const Sim3Tracker::Options& o = tracker_.options();
    return ne.photometric < o.min_photometric_residuals || ne.depth < o.min_depth_residuals ||
           !std::isfinite(ne.cost_sum);
  }
  void Count() {
    counts_.num_residuals = ne_.photometric + ne_.depth;
    counts_.good = ne_.good;
    counts_.bad = ne_.photometric - ne_.good;
    level_counts_.back() = {ne_.photometric, ne_.depth};
  }

  const Sim3Tracker& tracker_;
  const TrackingReference& reference_;
  const TrackingFrame& image_;
  const DepthPyramid& depth_;
  int lvl_ = 0;
  AlignedFloats depth_samples_;
  Sim3 S_, S_new_;
  Sim3Tracker::NormalEquations ne_, ne_new_;
  Counts counts_;
  std::vector<LevelCounts> level_counts_;
};

}  // namespace

Sim3TrackingResult Sim3Tracker::Track(const TrackingReference& reference,
                                      const TrackingFrame& current_image,
                                      const DepthPyramid& current_depth,
                                      const Sim3& S_ref_cur_guess) const {
  const Options& o = options_;
  const int need = o.schedule.coarsest_level + 1;
  if (reference.num_levels() < need || current_image.num_levels() < need ||
      static_cast<int>(current_depth.levels.size()) < need) {
    throw InputError("", 0, "Sim3 tracker: the pyramids have fewer levels than coarsest_level + 1");
  }
  for (int l = o.schedule.finest_level; l <= o.schedule.coarsest_level; ++l) {
    if (current_image.level(l).empty() ||
        current_depth.levels[l].width != current_image.level(l).width ||
        current_depth.levels[l].height != current_image.level(l).height ||
        current_image.level(l).width != reference.level(l).camera.width ||
        current_image.level(l).height != reference.level(l).camera.height) {
      throw InputError("", 0, "Sim3 tracker: pyramid sizes disagree at level " + std::to_string(l));
    }
  }

  Sim3TrackingResult result;
  Sim3Problem problem(*this, reference, current_image, current_depth, S_ref_cur_guess.Inverse());
  std::vector<SE3TrackingLevelStats> levels;
  const bool ok = RunLevenbergMarquardt(o, &problem, &levels);
  for (size_t i = 0; i < levels.size(); ++i) {
    Sim3TrackingLevelStats st;
    st.level = levels[i].level;
    st.iterations = levels[i].iterations;
    st.initial_cost = levels[i].initial_cost;
    st.final_cost = levels[i].final_cost;
    st.photometric_residuals = problem.level_counts()[i].photometric;
    st.depth_residuals = problem.level_counts()[i].depth;
    result.levels.push_back(st);
  }
  const Sim3& S_cur_ref = problem.S_cur_ref();
  if (!ok) {
    result.S_ref_cur = S_cur_ref.translation().allFinite() && std::isfinite(S_cur_ref.scale())
                           ? S_cur_ref.Inverse()
                           : S_ref_cur_guess;
    result.lost = true;
    result.loss = TrackingLoss::kDiverged;
    result.final_cost = std::numeric_limits<double>::infinity();
    return result;
  }
  const NormalEquations& ne = problem.normal_equations();

  result.S_ref_cur = S_cur_ref.Inverse();
  // H is for S_cur_ref' = Exp(δ) S_cur_ref. With S_ref_cur' = Exp(ε) S_ref_cur,
  // S_cur_ref' = S_cur_ref Exp(−ε) = Exp(−Ad(S_cur_ref) ε) S_cur_ref, so δ = −Ad ε and the
  // quadratic form δᵀ H δ becomes εᵀ (Adᵀ H Ad) ε.
  const Mat7 Ad = S_cur_ref.Adjoint();
  result.information = Ad.transpose() * ne.H * Ad;
  result.photometric_residuals = ne.photometric;
  result.depth_residuals = ne.depth;
  result.good_fraction = ne.photometric > 0 ? double(ne.good) / ne.photometric : 0.0;
  result.final_cost = result.levels.back().final_cost;
  if (result.good_fraction < o.min_good_fraction) {
    result.loss = TrackingLoss::kLowGoodFraction;
  } else if (!(result.final_cost <= o.max_final_cost)) {
    result.loss = TrackingLoss::kHighCost;
  } else {
    result.loss = TrackingLoss::kNone;
  }
  result.lost = result.loss != TrackingLoss::kNone;
  return result;
}

}  // namespace rsslam

#include "rsslam/rs/readout_search.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "rsslam/util/error.h"

namespace rsslam::rs {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double Mean(const std::vector<double>& v) {
  double s = 0;
  long n = 0;
  for (double x : v) {
    if (std::isfinite(x)) {
      s += x;
      ++n;
    }
  }
  return n > 0 ? s / n : kNaN;
}

// The `q` quantile (0..1) of `v` by linear interpolation between order statistics.
double Quantile(std::vector<double> v, double q) {
  RSSLAM_CHECK(!v.empty());
  std::sort(v.begin(), v.end());
  const double at = q * (v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(at));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (at - lo) * (v[hi] - v[lo]);
}

// Runs grouped per candidate (sorted by readout), each group's runs in the order given.
std::vector<std::vector<const ReadoutRun*>> Group(const std::vector<ReadoutRun>& runs) {
  std::vector<const ReadoutRun*> sorted;
  for (const ReadoutRun& r : runs) sorted.push_back(&r);
  std::stable_sort(sorted.begin(), sorted.end(), [](const ReadoutRun* a, const ReadoutRun* b) {
    return a->readout_s < b->readout_s;
  });
  std::vector<std::vector<const ReadoutRun*>> groups;
  for (const ReadoutRun* r : sorted) {
    if (groups.empty() || groups.back().front()->readout_s != r->readout_s) groups.emplace_back();
    groups.back().push_back(r);
  }
  return groups;
}

// How far the curve rises from the local minimum at admissible position k before it reaches a
// lower point (or the edge) on each side; the dip's prominence is the smaller rise (the only
// one at an edge).
double Prominence(const std::vector<double>& s, size_t k) {
  double rise[2] = {-1.0, -1.0};
  for (int side = 0; side < 2; ++side) {
    const int step = side == 0 ? -1 : 1;
    double highest = s[k];
    bool any = false;
    for (long i = static_cast<long>(k) + step; i >= 0 && i < static_cast<long>(s.size());
         i += step) {
      if (s[i] < s[k]) break;
      highest = std::max(highest, s[i]);
      any = true;
    }
    if (any) rise[side] = highest - s[k];
  }
  if (rise[0] < 0) return std::max(0.0, rise[1]);
  if (rise[1] < 0) return rise[0];
  return std::min(rise[0], rise[1]);
}

// Vertex of the parabola through (x0, y0), (x1, y1), (x2, y2), y1 the lowest: with
// d0 = x0 − x1, d2 = x2 − x1, e0 = y0 − y1, e2 = y2 − y1 ≥ 0 it is at
// x1 + (d0² e2 − d2² e0) / (2 (d0 e2 − d2 e0)), inside [x0, x2]; x1 when the three are level.
double ParabolaVertex(double x0, double y0, double x1, double y1, double x2, double y2) {
  const double d0 = x0 - x1, d2 = x2 - x1, e0 = y0 - y1, e2 = y2 - y1;
  const double denominator = 2.0 * (d0 * e2 - d2 * e0);
  if (!(std::abs(denominator) > 0.0)) return x1;
  return std::clamp(x1 + (d0 * d0 * e2 - d2 * d2 * e0) / denominator, x0, x2);
}

// Moving-block bootstrap: blocks of ⌈√n⌉ consecutive frames, and the seeds (run positions in
// each group, the same for every candidate so that runs of one seed stay paired). One curve of
// candidate scores per resample.
std::vector<std::vector<double>> BootstrapCurves(
    const std::vector<std::vector<const ReadoutRun*>>& groups, size_t n,
    const ReadoutSearchOptions& options) {
  std::mt19937_64 rng(options.seed);
  const size_t block = std::max<size_t>(1, static_cast<size_t>(std::ceil(std::sqrt(n))));
  size_t seeds = groups.front().size();
  for (const auto& g : groups) seeds = std::min(seeds, g.size());
  std::vector<std::vector<double>> curves;
  std::vector<double> weight(n);
  for (int b = 0; b < options.bootstrap_samples && n > 0; ++b) {
    std::fill(weight.begin(), weight.end(), 0.0);
    for (size_t got = 0; got < n;) {
      const size_t start = std::uniform_int_distribution<size_t>(0, n - std::min(block, n))(rng);
      for (size_t f = start; f < start + block && f < n && got < n; ++f, ++got) weight[f] += 1;
    }
    std::vector<size_t> pick(seeds);
    for (size_t& p : pick) p = std::uniform_int_distribution<size_t>(0, seeds - 1)(rng);
    std::vector<double> curve;
    for (const auto& g : groups) {
      double sum = 0;
      for (size_t p : pick) {
        double ws = 0, w = 0;
        for (size_t f = 0; f < n; ++f) {
          const double v = g[p]->frame_costs[f];
          if (std::isfinite(v) && weight[f] > 0) {
            ws += weight[f] * v;
            w += weight[f];
          }
        }
        sum += w > 0 ? ws / w : kNaN;
      }
      curve.push_back(sum / seeds);
    }
    curves.push_back(std::move(curve));
  }
  return curves;
}

// The curve's noise, per score: the median over neighbouring admissible candidates of the
// bootstrap spread of their difference, over √2. Differences, because the frames a resample
// draws move all scores together and scale the whole curve; neither blurs its shape.
double CurveNoise(const std::vector<std::vector<double>>& curves,
                  const std::vector<bool>& admissible) {
  std::vector<size_t> a;
  for (size_t i = 0; i < admissible.size(); ++i) {
    if (admissible[i]) a.push_back(i);
  }
  std::vector<double> spreads;
  for (size_t k = 1; k < a.size(); ++k) {
    double m = 0, m2 = 0;
    int count = 0;
    for (const auto& curve : curves) {
      const double d = curve[a[k]] - curve[a[k - 1]];
      if (!std::isfinite(d)) continue;
      m += d;
      m2 += d * d;
      ++count;
    }
    if (count > 1) {
      const double var = std::max(0.0, m2 / count - (m / count) * (m / count));
      spreads.push_back(std::sqrt(var / 2.0));
    }
  }
  return spreads.empty() ? 0.0 : Quantile(spreads, 0.5);
}

// Vertex of the symmetric V through the three points (equiangular line fitting): both lines
// with the steeper side's slope. A second model of a dip's bottom beside the parabola; where
// the two disagree, the grid does not pin the minimum down.
double VeeVertex(double x0, double y0, double x1, double y1, double x2, double y2) {
  const double slope = std::max((y0 - y1) / (x1 - x0), (y2 - y1) / (x2 - x1));
  if (!(slope > 0.0)) return x1;
  return std::clamp(x1 + (y0 - y2) / (2.0 * slope), x0, x2);
}

}  // namespace

double MeanScoredCost(const ReadoutRun& run) { return Mean(run.frame_costs); }

const char* ToString(CurveShape shape) {
  switch (shape) {
    case CurveShape::kSingleDip:
      return "single dip";
    case CurveShape::kSeveralDips:
      return "several dips";
    case CurveShape::kFlat:
      return "flat";
  }
  return "unknown";
}

std::vector<double> ReadoutGrid(double min_s, double max_s, int steps) {
  if (!(min_s >= 0.0) || !(max_s > min_s) || !std::isfinite(max_s))
    throw InputError("", 0, "readout range must satisfy 0 <= min < max (seconds)");
  if (steps < 2) throw InputError("", 0, "readout grid needs at least 2 steps");
  std::vector<double> grid(steps);
  for (int i = 0; i < steps; ++i) grid[i] = min_s + (max_s - min_s) * i / (steps - 1);
  return grid;
}

std::vector<double> ZoomCandidates(const std::vector<double>& x, int best, int points,
                                   double limit_s) {
  RSSLAM_CHECK(best >= 0 && static_cast<size_t>(best) < x.size() && x.size() >= 2);
  if (points <= 0) return {};
  const size_t b = static_cast<size_t>(best);
  const double below = b > 0 ? x[b] - x[b - 1] : x[b + 1] - x[b];
  const double above = b + 1 < x.size() ? x[b + 1] - x[b] : x[b] - x[b - 1];
  const double lo = std::max(0.0, x[b] - below);
  double hi = x[b] + above;
  if (limit_s > 0) hi = std::min(hi, limit_s * (1.0 - 1e-3));
  if (!(hi > lo)) return {};
  const auto known = [&](double t) {
    return std::any_of(x.begin(), x.end(), [&](double c) { return std::abs(c - t) < 1e-9; });
  };
  // `points` + 1 interior points when the best is one of them (a bracket symmetric about it),
  // else `points`.
  for (int parts : {points + 2, points + 1}) {
    std::vector<double> out;
    for (int i = 1; i < parts; ++i) {
      const double t = lo + (hi - lo) * i / parts;
      if (!known(t)) out.push_back(t);
    }
    if (static_cast<int>(out.size()) == points) return out;
  }
  std::vector<double> out;
  for (int i = 1; i <= points; ++i) {
    const double t = lo + (hi - lo) * i / (points + 1);
    if (!known(t)) out.push_back(t);
  }
  return out;
}

std::vector<ReadoutCandidate> ScoreCandidates(const std::vector<ReadoutRun>& runs) {
  std::vector<ReadoutCandidate> out;
  for (const auto& group : Group(runs)) {
    ReadoutCandidate c;
    c.readout_s = group.front()->readout_s;
    double sum = 0, lo = std::numeric_limits<double>::infinity(), hi = -lo;
    int usable = 0;
    for (const ReadoutRun* r : group) {
      c.lost_frames = std::max(c.lost_frames, r->lost_frames);
      c.mean_lost_frames += static_cast<double>(r->lost_frames) / group.size();
      for (double x : r->frame_costs) c.scored_frames += std::isfinite(x);
      const double m = Mean(r->frame_costs);
      if (!std::isfinite(m)) continue;
      sum += m;
      lo = std::min(lo, m);
      hi = std::max(hi, m);
      ++usable;
    }
    // A candidate with a failed run is not finite: every seed must be scored for the mean over
    // seeds to compare like with like.
    c.score = usable == static_cast<int>(group.size()) ? sum / usable : kNaN;
    c.seed_spread = usable > 0 ? hi - lo : 0.0;
    out.push_back(c);
  }
  return out;
}

ReadoutEstimate AnalyseCurve(const std::vector<double>& x, const std::vector<double>& score,
                             const std::vector<bool>& admissible, double noise,
                             const ReadoutSearchOptions& options) {
  RSSLAM_CHECK(x.size() == score.size() && x.size() == admissible.size());
  std::vector<size_t> a;  // admissible positions
  for (size_t i = 0; i < x.size(); ++i) {
    if (i > 0) RSSLAM_CHECK(x[i] > x[i - 1]);
    if (admissible[i] && std::isfinite(score[i])) a.push_back(i);
  }
  if (a.empty()) throw InputError("", 0, "no readout candidate gave a usable run");
  std::vector<double> s;
  for (size_t i : a) s.push_back(score[i]);
  const size_t k_best = std::min_element(s.begin(), s.end()) - s.begin();
  const double best = s[k_best], worst = *std::max_element(s.begin(), s.end());

  ReadoutEstimate e;
  e.best_index = static_cast<int>(a[k_best]);
  e.readout_s = x[a[k_best]];
  e.noise = noise;
  e.spread = best > 0 ? (worst - best) / best : 0.0;
  e.contrast = worst > 0 ? best / worst : 1.0;
  e.at_grid_edge = (a[k_best] == 0 || a[k_best] + 1 == x.size());
  const double threshold = std::max(options.dip_noise_factor * noise, 1e-12 * std::abs(best));
  // Tied: within the noise, or within the relative range below which a curve is flat.
  const double tie = std::max(threshold, options.flat_relative_range * best);
  e.tied_low_s = e.tied_high_s = e.readout_s;
  for (size_t k = 0; k < s.size(); ++k) {
    if (s[k] - best > tie) continue;
    e.tied_low_s = std::min(e.tied_low_s, x[a[k]]);
    e.tied_high_s = std::max(e.tied_high_s, x[a[k]]);
  }
  if (worst - best <= threshold || worst - best <= options.flat_relative_range * best) {
    e.shape = CurveShape::kFlat;
    e.dips = {e.best_index};
    return e;
  }
  for (size_t k = 0; k < s.size(); ++k) {
    const bool left_ok = k == 0 || s[k] <= s[k - 1];
    const bool right_ok = k + 1 == s.size() || s[k] < s[k + 1];
    if (k == k_best || (left_ok && right_ok && Prominence(s, k) > threshold))
      e.dips.push_back(static_cast<int>(a[k]));
  }
  e.shape = e.dips.size() > 1 ? CurveShape::kSeveralDips : CurveShape::kSingleDip;
  // Refine only inside a single dip, between admissible neighbours of the best grid point.
  const size_t b = a[k_best];
  if (e.shape != CurveShape::kSingleDip || e.at_grid_edge || !admissible[b - 1] ||
      !admissible[b + 1] || !std::isfinite(score[b - 1]) || !std::isfinite(score[b + 1]))
    return e;
  e.readout_s = ParabolaVertex(x[b - 1], score[b - 1], x[b], score[b], x[b + 1], score[b + 1]);
  e.vee_s = VeeVertex(x[b - 1], score[b - 1], x[b], score[b], x[b + 1], score[b + 1]);
  e.refined = true;
  return e;
}

ReadoutEstimate ChooseReadout(const std::vector<ReadoutRun>& runs,
                              const ReadoutSearchOptions& options) {
  if (runs.empty()) throw InputError("", 0, "no readout candidate gave a usable run");
  const size_t n = runs.front().frame_costs.size();
  for (const ReadoutRun& r : runs) {
    if (r.frame_costs.size() != n)
      throw InputError("", 0, "readout runs must score the same frames");
  }
  const auto groups = Group(runs);
  const std::vector<ReadoutCandidate> c = ScoreCandidates(runs);
  double fewest_lost = std::numeric_limits<double>::infinity();
  for (const auto& k : c) {
    if (std::isfinite(k.score)) fewest_lost = std::min(fewest_lost, k.mean_lost_frames);
  }
  std::vector<double> x, score;
  std::vector<bool> admissible;
  for (const auto& k : c) {
    x.push_back(k.readout_s);
    score.push_back(k.score);
    admissible.push_back(std::isfinite(k.score) &&
                         k.mean_lost_frames <= fewest_lost + options.lost_frames_tolerance * n);
  }

  const std::vector<std::vector<double>> curves = BootstrapCurves(groups, n, options);
  const double noise = CurveNoise(curves, admissible);

  ReadoutEstimate e = AnalyseCurve(x, score, admissible, noise, options);
  std::vector<double> estimates;
  for (const auto& curve : curves) {
    std::vector<bool> ok = admissible;
    for (size_t i = 0; i < ok.size(); ++i) ok[i] = ok[i] && std::isfinite(curve[i]);
    if (std::none_of(ok.begin(), ok.end(), [](bool v) { return v; })) continue;
    estimates.push_back(AnalyseCurve(x, curve, ok, noise, options).readout_s);
  }
  e.bootstrap_samples = static_cast<int>(estimates.size());
  e.interval_low_s = e.interval_high_s = e.readout_s;
  if (!estimates.empty()) {
    e.interval_low_s = std::min(e.readout_s, Quantile(estimates, 0.5 - options.level / 2));
    e.interval_high_s = std::max(e.readout_s, Quantile(estimates, 0.5 + options.level / 2));
  }
  // Nor better than the readouts the curve cannot tell from the best; a refined estimate no
  // better than the two models of the dip's bottom agree, one that stays on a grid point only
  // to the grid's resolution.
  e.interval_low_s = std::min(e.interval_low_s, e.tied_low_s);
  e.interval_high_s = std::max(e.interval_high_s, e.tied_high_s);
  if (e.refined) {
    e.interval_low_s = std::min(e.interval_low_s, e.vee_s);
    e.interval_high_s = std::max(e.interval_high_s, e.vee_s);
  } else {
    const size_t b = static_cast<size_t>(e.best_index);
    if (b > 0) e.interval_low_s = std::min(e.interval_low_s, 0.5 * (x[b - 1] + x[b]));
    if (b + 1 < x.size()) e.interval_high_s = std::max(e.interval_high_s, 0.5 * (x[b] + x[b + 1]));
  }
  return e;
}

}  // namespace rsslam::rs

// Choosing the rolling-shutter readout time t_r from a sequence (calibrate-readout): the system
// is run with a grid of candidate readouts (and, to average, several seeds of the random initial
// depth), each run scored by its per-frame tracking cost; the readout that explains the images
// best (the frame's rows, rectified or placed at their own times, line up with the map) gives
// the lowest mean cost. This module holds the choice, independent of how runs are made, and
// says how sure it is:
//   - the curve's shape: one dip, several dips (two readouts explain the images about as well),
//     or flat (the sequence cannot tell readouts apart), judged against the curve's noise;
//   - the estimate: the best candidate, refined by the vertex of the parabola through it and its
//     neighbours only when the curve has a single dip (a bracket across two dips is no parabola);
//   - a confidence interval from a moving-block bootstrap over frames (consecutive frames' costs
//     are correlated, so blocks of frames are resampled, the same frames for every candidate) and
//     over seeds, repeating the whole choice on each resample, widened to hold the vertex of a
//     symmetric V through the same three points (a second model of the dip's bottom) and every
//     candidate the curve cannot tell from the best (within its noise, or within
//     flat_relative_range of the best score: a flat-bottomed dip).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace rsslam::rs {

// One run: a candidate readout with one seed.
struct ReadoutRun {
  double readout_s = 0.0;
  // The cost of every frame of the sequence in order (the same frames for every run); NaN where
  // the frame was not scored (the bootstrap, a lost or relocalised frame).
  std::vector<double> frame_costs;
  long lost_frames = 0;
};

// A run's mean cost over its scored frames (NaN when it has none).
double MeanScoredCost(const ReadoutRun& run);

// A candidate readout's score over its runs.
struct ReadoutCandidate {
  double readout_s = 0.0;
  double score = 0.0;        // mean over seeds of the mean frame cost; not finite: no usable run
  double seed_spread = 0.0;  // max − min of the seeds' mean costs (0 with one seed)
  long lost_frames = 0;      // the most any of its runs lost
  double mean_lost_frames = 0.0;  // lost per run, over its runs
  long scored_frames = 0;         // frames with a cost, summed over its runs
};

enum class CurveShape { kSingleDip, kSeveralDips, kFlat };
const char* ToString(CurveShape shape);

struct ReadoutEstimate {
  double readout_s = 0.0;     // the estimate (refined between grid points where allowed)
  int best_index = -1;        // the candidate with the lowest score among the admissible
  bool refined = false;       // a parabola through best and neighbours gave the estimate
  double vee_s = 0.0;         // refined: the vertex of a symmetric V through the same points
  bool at_grid_edge = false;  // the best candidate is the first or last: widen the range
  CurveShape shape = CurveShape::kSingleDip;
  std::vector<int> dips;  // the admissible candidates at the bottom of each dip
  double spread = 0.0;    // (worst − best) / best over the admissible candidates
  double noise = 0.0;     // the curve's noise: bootstrap standard error of a score
  // Lowest score over the score of the worst admissible candidate (1 − spread / (1 + spread)).
  double contrast = 0.0;
  // The confidence interval of the estimate (the `level` central part of the bootstrap
  // estimates, holding the tied span and the V vertex, at least the grid's resolution when not
  // refined), and the tied span: the candidates whose score is within dip_noise_factor noise or
  // flat_relative_range of the best (the readouts the curve cannot tell apart from the best).
  double interval_low_s = 0.0, interval_high_s = 0.0;
  double tied_low_s = 0.0, tied_high_s = 0.0;
  int bootstrap_samples = 0;
};

struct ReadoutSearchOptions {
  int bootstrap_samples = 400;  // resamples of frames (and seeds) for the interval
  double level = 0.9;           // central probability of the interval
  // A dip counts when it rises by more than this many noise standard errors on both sides
  // (topographic prominence); a curve whose range is below it is flat.
  double dip_noise_factor = 3.0;
  // A curve whose range is below this fraction of its best score is flat whatever the noise: a
  // readout that changes the residual by less cannot be told from model error.
  double flat_relative_range = 0.03;
  // A candidate is admissible when its runs lose at most this fraction of the sequence's frames
  // more, on average, than the candidate that loses fewest (a lost frame adds no cost, so one
  // that loses many could look best; one frame lost in one seed says nothing of the readout).
  double lost_frames_tolerance = 0.02;
  uint64_t seed = 1;  // of the bootstrap's resampling
};

// Scores of `runs` per candidate (runs grouped by equal readout_s, sorted by readout).
std::vector<ReadoutCandidate> ScoreCandidates(const std::vector<ReadoutRun>& runs);

// The choice over `runs` (every run's frame_costs the same length; InputError otherwise, and
// when no candidate has a usable run). A candidate that loses more frames than the fewest any
// candidate loses (beyond lost_frames_tolerance) is not admissible.
ReadoutEstimate ChooseReadout(const std::vector<ReadoutRun>& runs,
                              const ReadoutSearchOptions& options = {});

// Shape, dips and the refined best of a curve alone (scores sorted by readout, strictly
// increasing; `admissible` flags the candidates that may be chosen), with the curve's noise given.
ReadoutEstimate AnalyseCurve(const std::vector<double>& readout_s, const std::vector<double>& score,
                             const std::vector<bool>& admissible, double noise,
                             const ReadoutSearchOptions& options = {});

// The grid [min_s, max_s] with `steps` points (steps >= 2, 0 <= min_s < max_s; InputError).
std::vector<double> ReadoutGrid(double min_s, double max_s, int steps);

// A second, finer stage about a single dip's best candidate `best` of the sorted `candidates`:
// `points` new readouts spread evenly over the bracket between its neighbours (at the grid's
// edge, one grid step beyond it, but not below 0 nor at or above `limit_s`, e.g. the frame
// interval), leaving out those already candidates. Empty when `points` is 0.
std::vector<double> ZoomCandidates(const std::vector<double>& candidates, int best, int points,
                                   double limit_s);

}  // namespace rsslam::rs

// Choosing the rolling-shutter readout time t_r from a sequence (issue 8, "calibrate-readout"):
// the system is run with a grid of candidate readouts and each run is scored by its tracking
// residual; the readout that explains the images best (rectified rows line up with the map)
// gives the lowest residual. This module holds the choice, independent of how runs are made:
// the best candidate, refined by the vertex of the parabola through it and its two neighbours
// (the residual is smooth in t_r near its minimum), and how sure that choice is.
#pragma once

#include <string>
#include <vector>

namespace rsslam::rs {

struct ReadoutCandidate {
  double readout_s = 0.0;
  // Mean tracking cost of the run (lower is better); not finite: the run failed.
  double score = 0.0;
  // Frames reported lost: a candidate that loses more frames than the best one is not chosen,
  // whatever its score (a lost frame adds no residual).
  long lost_frames = 0;
};

struct ReadoutEstimate {
  double readout_s = 0.0;      // the estimate (refined between grid points where possible)
  int best_index = -1;         // the candidate with the lowest score among the admissible
  bool refined = false;        // a parabola through best and neighbours gave the estimate
  bool at_grid_edge = false;   // the best candidate is the first or last: widen the range
  // Lowest score over the score of the worst admissible candidate: close to 1 means the
  // residual barely depends on t_r (too little motion in the sequence to tell).
  double contrast = 0.0;
};

// `candidates` sorted by readout_s, strictly increasing (InputError otherwise), at least one
// with a finite score (InputError otherwise).
ReadoutEstimate ChooseReadout(const std::vector<ReadoutCandidate>& candidates);

// The grid [min_s, max_s] with `steps` points (steps >= 2, 0 <= min_s < max_s; InputError).
std::vector<double> ReadoutGrid(double min_s, double max_s, int steps);

}  // namespace rsslam::rs

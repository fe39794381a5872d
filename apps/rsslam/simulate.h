// `rsslam simulate` as a function, so `rsslam demo` renders its sequence pair the same way.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace rsslam::app {

struct SimulateArgs {
  std::string out;
  std::string preset = "slow";
  std::string scene = "room";
  // A recorded camera trajectory to render along instead of the preset (TUM or EuRoC csv).
  std::string trajectory;
  std::string trajectory_format = "auto";
  double start_s = -1.0;     // seconds after the recording's first sample; < 0: earliest
  std::string body_to_cam;   // EuRoC: T_b_c (as eval's --body-to-cam)
  int frames = -1;           // -1: from --duration
  double duration_s = -1.0;  // -1: 10 s
  double fps = 30.0;
  double readout_s = 0.030;
  int width = 640, height = 480;
  double fx = 500.0, fy = 0.0;  // fy 0: = fx
  double cx = NAN, cy = NAN;    // NaN: image centre
  uint64_t seed = 0;
  double speed_scale = 1.0;
  double noise_sigma = 0.0;
  double exposure_change = 0.0;
  int supersample = 2;
  std::vector<std::string> textures;  // {} or {"natural"}, {"procedural"}, or image files
  bool write_depth = false;
  bool quiet = false;
};

// Renders DIR/gs and DIR/rs and writes DIR/sequence.json (see cmd_simulate.cc for the layout);
// InputError on bad arguments.
int RunSimulate(const SimulateArgs& a);

}  // namespace rsslam::app

// Simulated frames for the system's end-to-end tests: a simulator preset at 320×240 (scene seed 2,
// motion seed 3, 30 frames per second from t = 1 s), global shutter, cheap enough for a test.
#pragma once

#include <functional>
#include <utility>
#include <vector>

#include "rsslam/sim/sim.h"

namespace rsslam::system::testing {

struct TestSequence {
  PinholeCamera camera;
  std::vector<double> t_s;
  std::vector<ImageF> images;
  ImageF first_z_m;  // the first frame's true z-depth
  Trajectory ground_truth;
};

// `gain_of_frame(k)`: frame k's exposure gain (sim::FrameEffects::gain; empty: 1).
inline TestSequence RenderTestSequence(sim::MotionPreset preset, int frames,
                                       const std::function<double(int)>& gain_of_frame = {}) {
  TestSequence s;
  sim::SceneOptions so;
  so.seed = 2;
  so.texels_per_m = 80;
  s.camera = PinholeCamera::Centred(320, 240, 250);
  sim::RenderOptions ro;
  ro.supersample = 2;
  const sim::Renderer renderer(sim::Scene::Build(so), s.camera, ro);
  sim::MotionOptions mo;
  mo.preset = preset;
  mo.seed = 3;
  const sim::ContinuousTrajectory traj = sim::MakeTrajectory(mo, renderer.scene());
  for (int k = 0; k < frames; ++k) {
    const double t = 1.0 + k / 30.0;
    sim::FrameEffects effects;
    if (gain_of_frame) effects.gain = gain_of_frame(k);
    sim::RenderedFrame f = renderer.RenderGlobalShutter(traj.T_w_c(t), effects);
    if (k == 0) s.first_z_m = f.depth;
    s.t_s.push_back(t);
    s.images.push_back(std::move(f.image));
    s.ground_truth.push_back({t, traj.T_w_c(t)});
  }
  return s;
}

}  // namespace rsslam::system::testing

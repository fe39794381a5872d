// sim/: synthetic textured scenes, continuous hand-held trajectories, global- and rolling-shutter
// rendering with exact ground truth (issue "rsslam simulate"). This header is the contract other
// modules' tests rely on; the implementation may add to it but not change these signatures.
//
//   Scene scene = Scene::Build({});                                  // scene.h
//   ContinuousTrajectory traj = MakeTrajectory({MotionPreset::kFast}, scene);   // trajectory.h
//   Renderer renderer(scene, camera, {});                            // render.h
//   RenderedFrame gs = renderer.RenderGlobalShutter(traj.T_w_c(t));  // image + z-depth
//   ImageF rs = renderer.RenderRollingShutter([&](double s) { return traj.T_w_c(s); }, t, 0.03);
#pragma once

#include "rsslam/sim/render.h"
#include "rsslam/sim/scene.h"
#include "rsslam/sim/trajectory.h"

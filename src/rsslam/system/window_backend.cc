#include "rsslam/system/window_backend.h"

#include <algorithm>
#include <cmath>

namespace rsslam::system {

WindowBackend::WindowBackend(const SystemOptions& options) : options_(options) {}

Sim3 WindowBackend::PoseOf(int i) const {
  const window::WindowFrame& f = window_->frame(i);
  return Sim3(f.T_W_k.so3(), f.scale, f.T_W_k.translation());
}

std::vector<optim::PoseGraphEdge> WindowBackend::OnKeyframe(const KeyframeSlot& old,
                                                            const Sim3& S_w_old,
                                                            const KeyframeSlot& made,
                                                            const Sim3& S_old_made) {
  if (!window_) {
    // Keyframes are rectified in the rolling-shutter modes: every window frame is a global
    // shutter camera (velocities held at zero, the projection without row times).
    window_ = std::make_unique<window::Window>(options_.window, options_.camera,
                                               RollingShutterTiming{}, /*estimate_velocity=*/false,
                                               options_.tracking.tracker.estimate_affine);
  }
  int host = window_->Find(old.id);
  if (host < 0) {
    window_->AddFrame(old.id, old.t_s, S_w_old.ToSE3(), S_w_old.scale(), old.kf.frame.image(0));
    host = window_->size() - 1;
  }
  const int hosts = std::max(1, options_.window.num_keyframes - 1);
  window_->AddPoints(host, old.kf.depth, options_.window.num_points / hosts);
  const Sim3 S_W_made = PoseOf(host) * S_old_made;
  window_->AddFrame(made.id, made.t_s, S_W_made.ToSE3(), S_W_made.scale(), made.kf.frame.image(0));
  window_->Optimize();
  if (!AgreesWithTracking(S_old_made)) {
    // Diverged (or the tracking did): the graph keeps the tracking's edge for this pair, and the
    // window starts again from the new keyframe.
    window_.reset();
    return {};
  }
  std::vector<optim::PoseGraphEdge> edges = Edges();
  while (window_->size() > options_.window.num_keyframes) window_->MarginalizeOldest();
  return edges;
}

bool WindowBackend::AgreesWithTracking(const Sim3& S_old_made) const {
  const int n = window_->size();
  const Sim3 S_window = PoseOf(n - 2).Inverse() * PoseOf(n - 1);
  const double rotation_deg =
      (S_window.so3().Inverse() * S_old_made.so3()).Log().norm() * 180.0 / M_PI;
  const double translation = (S_window.translation() - S_old_made.translation()).norm() /
                             std::max(1e-12, S_old_made.translation().norm());
  return rotation_deg <= options_.window.max_edge_change_deg &&
         translation <= options_.window.max_edge_change_translation;
}

std::vector<optim::PoseGraphEdge> WindowBackend::Edges() {
  const std::vector<Mat6> information = window_->ConsecutiveInformation();
  std::vector<optim::PoseGraphEdge> edges;
  for (int i = 0; i + 1 < window_->size(); ++i) {
    optim::PoseGraphEdge e;
    e.from = window_->frame(i).id;
    e.to = window_->frame(i + 1).id;
    e.S_from_to = PoseOf(i).Inverse() * PoseOf(i + 1);
    // The window's translation perturbation is in window units, the edge's in the `to`
    // keyframe's: v_W = s_to v_to.
    Mat6 D = Mat6::Identity();
    D.topLeftCorner<3, 3>() *= window_->frame(i + 1).scale;
    Mat7 info = Mat7::Zero();
    info.topLeftCorner<6, 6>() = D * information[i] * D;
    // The window holds each keyframe's scale: the relative scale as the tracking made it, with a
    // weight of the translation's order (as the odometry edge).
    info(6, 6) = info.topLeftCorner<3, 3>().trace() / 3.0;
    e.information = info;
    edges.push_back(e);
  }
  return edges;
}

}  // namespace rsslam::system

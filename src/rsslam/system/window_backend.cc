#include "rsslam/system/window_backend.h"

#include <algorithm>
#include <cmath>

#include "rsslam/window/depth_correction.h"
#include "rsslam/window/raw_rows.h"

namespace rsslam::system {
namespace {

// A velocity in a keyframe's units per second in window units (lengths × the keyframe's scale).
Vec6 InWindowUnits(Vec6 velocity, double scale) {
  velocity.head<3>() *= scale;
  return velocity;
}

}  // namespace

WindowBackend::WindowBackend(const SystemOptions& options)
    : options_(options),
      raw_(options.rolling_shutter.mode == RollingShutterMode::kAware &&
           !options.timing.is_global_shutter()) {}

Sim3 WindowBackend::PoseOf(int i) const {
  const window::WindowFrame& f = window_->frame(i);
  return Sim3(f.T_W_k.so3(), f.scale, f.T_W_k.translation());
}

const WindowBackend::RawFrame* WindowBackend::FindRaw(int id) const {
  for (const RawFrame& r : raw_frames_) {
    if (r.id == id) return &r;
  }
  return nullptr;
}

bool WindowBackend::AddOld(const KeyframeSlot& old, const Sim3& S_w_old) {
  if (!raw_) {
    window_->AddFrame(old.id, old.t_s, S_w_old.ToSE3(), S_w_old.scale(), old.kf.frame.image(0));
    return true;
  }
  const RawFrame* r = FindRaw(old.id);
  if (r == nullptr) return false;  // a keyframe relocalised onto: only its rectified image is kept
  window_->AddFrame(old.id, old.t_s, S_w_old.ToSE3(), S_w_old.scale(), r->image,
                    InWindowUnits(r->velocity, S_w_old.scale()));
  return true;
}

void WindowBackend::AddPoints(int host, const KeyframeSlot& kf) {
  const int budget = options_.window.num_points / std::max(1, options_.window.num_keyframes - 1);
  if (!raw_) {
    window_->AddPoints(host, kf.kf.depth, budget);
    return;
  }
  // The points are chosen in the rectified image, where the depth is; the rectification's
  // velocity says where in the raw image each one was seen.
  const KeyframeRowMotion motion{FindRaw(kf.id)->velocity, options_.timing};
  const KeyframeRows rows(motion, options_.camera, options_.camera);
  const std::vector<window::Candidate> chosen =
      window::SelectCandidates(kf.kf.frame.image(0), kf.kf.depth, budget, options_.window,
                               window::kRawRowsCandidatesPerCell);
  window_->AddPoints(host, window::InRawRows(chosen, rows, window_->frame(host).image.image()));
}

std::vector<optim::PoseGraphEdge> WindowBackend::OnKeyframe(const KeyframeSlot& old,
                                                            const Sim3& S_w_old,
                                                            KeyframeSlot& made,
                                                            const Sim3& S_old_made,
                                                            const RawKeyframeFrame& made_raw) {
  if (raw_) {
    if (made_raw.image == nullptr) {  // not a frame of the aware tracker: nothing to continue
      Reset();
      return {};
    }
    // Lengths in the new keyframe's units: the old one's divided by S_old_made's scale.
    RawFrame r{made.id, *made_raw.image, made_raw.velocity};
    r.velocity.head<3>() /= S_old_made.scale();
    raw_frames_.push_back(std::move(r));
  }
  if (!window_) {
    // The velocities stay the tracked ones: the keyframes are too far apart for the window to
    // tell them better (estimated there, they were worse on the twins: docs/window.md).
    window_ = std::make_unique<window::Window>(
        options_.window, options_.camera, raw_ ? options_.timing : RollingShutterTiming{},
        /*estimate_velocity=*/false, options_.tracking.tracker.estimate_affine);
  }
  int host = window_->Find(old.id);
  if (host < 0 && AddOld(old, S_w_old)) host = window_->size() - 1;
  if (host >= 0) AddPoints(host, old);
  const Sim3 S_W_made = (host >= 0 ? PoseOf(host) : S_w_old) * S_old_made;
  const RawFrame* made_frame = raw_ ? FindRaw(made.id) : nullptr;
  if (made_frame) {
    window_->AddFrame(made.id, made.t_s, S_W_made.ToSE3(), S_W_made.scale(), made_frame->image,
                      InWindowUnits(made_frame->velocity, S_W_made.scale()));
  } else {
    window_->AddFrame(made.id, made.t_s, S_W_made.ToSE3(), S_W_made.scale(),
                      made.kf.frame.image(0));
  }
  if (window_->size() < 2) return {};
  window_->Optimize();
  ++solves_;
  if (!AgreesWithTracking(S_old_made)) {
    // Diverged (or the tracking did): the graph keeps the tracking's edge for this pair, and the
    // window starts again from the new keyframe.
    ++rejected_;
    window_.reset();
    ForgetRawFramesBut(made.id);
    return {};
  }
  std::vector<optim::PoseGraphEdge> edges = Edges();
  CorrectNewestDepth(&made.kf.depth);
  while (window_->size() > options_.window.num_keyframes) window_->MarginalizeOldest();
  ForgetRawFramesBut(-1);
  return edges;
}

void WindowBackend::ForgetRawFramesBut(int id) {
  raw_frames_.erase(std::remove_if(raw_frames_.begin(), raw_frames_.end(),
                                   [&](const RawFrame& r) {
                                     return r.id != id && !(window_ && window_->Find(r.id) >= 0);
                                   }),
                    raw_frames_.end());
  // The window has its own copy of their images; only the newest may have to start a new window.
  for (size_t i = 0; i + 1 < raw_frames_.size(); ++i) raw_frames_[i].image = ImageF();
}

void WindowBackend::CorrectNewestDepth(DepthMap* depth) {
  const int newest = window_->size() - 1;
  const double scale = window_->frame(newest).scale;  // window units per keyframe unit
  std::vector<window::DepthSample> samples;
  for (const window::Window::SeenPoint& p : window_->PointsSeenFrom(newest)) {
    samples.push_back({p.pixel, p.idepth * scale});
  }
  if (window::CorrectDepth(samples, depth).applied) ++depth_corrections_;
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

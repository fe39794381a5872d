#include "rsslam/system/system.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <optional>

#include "rsslam/depth/depth_update.h"
#include "rsslam/depth/init.h"
#include "rsslam/depth/keyframe_selection.h"
#include "rsslam/depth/propagate.h"
#include "rsslam/loop/constraints.h"
#include "rsslam/rs/depth_grid.h"
#include "rsslam/rs/invalid_region.h"
#include "rsslam/rs/motion.h"
#include "rsslam/rs/rectifier.h"
#include "rsslam/system/global_shutter_keyframe.h"
#include "rsslam/system/oracle.h"
#include "rsslam/tracking/motion_trend.h"
#include "rsslam/tracking/rs_projection.h"
#include "rsslam/tracking/tracking_frame.h"
#include "rsslam/tracking/tracking_recovery.h"
#include "rsslam/util/error.h"
#include "rsslam/util/thread_priority.h"
#include "rsslam/util/timer.h"

namespace rsslam::system {
namespace {

// Fraction of pixels (on every second row and column) whose central-difference gradient
// magnitude reaches `min_gradient` grey levels per pixel: the pixels direct tracking and depth
// estimation can use.
double TexturedFraction(const ImageF& image, float min_gradient) {
  const int w = image.width(), h = image.height();
  int64_t textured = 0, total = 0;
  const float min_sq = 4.0f * min_gradient * min_gradient;  // (2 · g)², central differences
  for (int y = 1; y + 1 < h; y += 2) {
    const float* up = image.row(y - 1);
    const float* row = image.row(y);
    const float* down = image.row(y + 1);
    for (int x = 1; x + 1 < w; x += 2) {
      const float gx = row[x + 1] - row[x - 1], gy = down[x] - up[x];
      textured += gx * gx + gy * gy >= min_sq;
      ++total;
    }
  }
  return total > 0 ? static_cast<double>(textured) / total : 0.0;
}

// The aware tracker: the system's tracking options and the rolling-shutter options' prior.
RsSE3Tracker::Options AwareTrackerOptions(const SystemOptions& o) {
  RsSE3Tracker::Options r;
  r.base = o.tracking;
  r.velocity_prior_weight_v = o.rolling_shutter.aware_prior_weight_v;
  r.velocity_prior_weight_w = o.rolling_shutter.aware_prior_weight_w;
  r.motion_prior_weight_v = o.rolling_shutter.aware_motion_prior_weight_v;
  r.motion_prior_weight_w = o.rolling_shutter.aware_motion_prior_weight_w;
  r.motion_prior_trend = o.rolling_shutter.aware_motion_trend;
  r.motion_prior_huber_v = o.rolling_shutter.aware_motion_huber_v;
  r.motion_prior_huber_w = o.rolling_shutter.aware_motion_huber_w;
  r.free_velocity_coarsest_level = o.rolling_shutter.aware_free_velocity_coarsest_level;
  r.velocity_relative_to_target = o.rolling_shutter.aware_velocity_relative_to_target;
  r.hessian_per_level = o.rolling_shutter.aware_hessian_per_level;
  return r;
}

// The tracker of the extra rectify-and-track passes: the system's tracking options from
// RollingShutterOptions::extra_pass_coarsest_level down.
SE3Tracker::Options ExtraPassTrackerOptions(const SystemOptions& o) {
  SE3Tracker::Options r = o.tracking;
  if (o.rolling_shutter.extra_pass_coarsest_level >= 0)
    r.coarsest_level = o.rolling_shutter.extra_pass_coarsest_level;
  return r;
}

}  // namespace

struct System::KeyframeSlot {
  int id = 0;
  double t_s = 0;
  Keyframe kf;                                         // kf.S_w_kf under graph_mutex_
  std::shared_ptr<const TrackingReference> reference;  // rebuilt lazily after depth changes
  bool reference_dirty = true;
  int parent = -1;         // id of the keyframe it was made from (-1: the first)
  SE3 T_parent_kf;         // the pose it was tracked at in its parent, parent units
  float idepth_scale = 1;  // its depth normalisation (lengths in parent units / this scale)
  bool retired = false;    // mapping: replaced as the current keyframe once (its depth is final)
  int odometry_edge = -1;  // optimisation: index into edges_ of the edge parent → this (-1: none)
  bool finished = false;   // optimisation: its Sim(3) constraints were searched
  int depth_updates = 0;   // mapping: frames that refined its depth
  // Its rolling shutter was handled (RS modes): the image rectified, or raw with its row
  // cameras (Keyframe::rows, RollingShutterOptions::aware_keyframe).
  bool rectified = false;
  // Mapping: a raw keyframe's velocity waits for the next frame's pose (RefineKeyframeVelocity).
  bool velocity_pending = false;
  // Its image's brightness against its parent's (the tracked affine pair of the frame it was
  // made from, identity unless SE3Tracker::Options::estimate_affine) and against the first
  // keyframe's, composed along the parents: a frame's brightness against any keyframe follows
  // (relocalisation's guess).
  AffineBrightness brightness_parent, brightness_first;
};

// What tracking needs of the current keyframe, immutable once made: the threaded runner's
// mapping thread publishes a new one (a snapshot of the depth) after every depth update, and the
// tracking thread builds its reference.
struct System::KeyframeView {
  int id = -1;
  double t_s = 0;
  std::shared_ptr<const TrackingReference> reference;  // threaded snapshot: null
  // idepth, idepth_var, idepth_smoothed and valid (the reference, point usage, per-pixel
  // rectification depth); the mapping state of a DepthMap is left out of threaded snapshots.
  std::shared_ptr<const DepthMap> depth;
  const ImagePyramid* images = nullptr;  // the keyframe's pyramid (immutable, in its slot)
  float mean_idepth = 0;
  int parent = -1;  // as in KeyframeSlot: moves the motion model into this keyframe
  SE3 T_parent_kf;
  float idepth_scale = 1;
  int depth_updates = 0;   // as in KeyframeSlot (the keyframe decision during the bootstrap)
  bool rectified = false;  // as in KeyframeSlot
  KeyframeRowMotion rows;  // the keyframe's (Keyframe::rows; no motion unless raw)
  AffineBrightness brightness_parent;  // as in KeyframeSlot
};

// A tracked frame for the mapping stage.
struct System::MappingJob {
  bool valid = false;
  bool new_keyframe = false;  // make it a keyframe (else refine the keyframe's depth with it)
  bool droppable = false;     // threaded: may make room for a newer frame in the mapping queue
  int64_t index = 0;
  double t_s = 0;
  int keyframe_id = -1;  // T_kf_f is relative to this keyframe
  SE3 T_kf_f;
  SE3TrackingResult tracking;
  bool rectified = false;           // the processed image was rectified (a new keyframe's flag)
  Frame frame;                      // pyramid and gradients (the depth update)
  ImageF image;                     // the processed image (a new keyframe)
  std::vector<uint8_t> rect_valid;  // a new keyframe's rectifier mask (empty: all scene)
  // Aware mode with RsAwareDepth::kRows: the depth update searches the raw frame with the
  // tracked motion over its readout (depth/row_stereo.h) instead of `frame`.
  bool raw_rows = false;
  ImageF raw_image;
  // Aware mode with RsAwareKeyframe::kRaw: `image` is the raw frame, a keyframe with `velocity`.
  bool raw_keyframe = false;
  // Aware mode: the tracked velocity, first-row camera coordinates, keyframe_id's units per
  // second (the raw-rows depth update, a raw new keyframe's Keyframe::rows).
  Vec6 velocity = Vec6::Zero();
  // The frame's brightness against keyframe_id's (tracked; identity without affine estimation):
  // the depth update's SSD compares in it, and a new keyframe keeps it.
  AffineBrightness affine;
  // Rectify mode with RollingShutterOptions::delayed_depth_rectification: the raw frame, while
  // the delayed depth rectification holds the job (else empty).
  ImageF delayed_raw;
  // Aware mode with RollingShutterOptions::aware_next_velocity: the held job's velocity comes
  // from the next frame's pose (System::ApplyNextFrameVelocity).
  bool next_velocity = false;
};

// A new keyframe for the optimisation stage: its odometry edge and the keyframe it finished.
struct System::GraphJob {
  optim::PoseGraphEdge odometry;
  int new_id = -1;
  int finished_id = -1;
  // The finished keyframe's tracking reference when it was built from its final depth (its
  // alignment data reuses it), else null.
  std::shared_ptr<const TrackingReference> finished_reference;
};

System::System(const SystemOptions& options)
    : options_(options),
      tracker_(options.tracking),
      extra_pass_tracker_(ExtraPassTrackerOptions(options)),
      rs_tracker_(AwareTrackerOptions(options)) {
  options_.Check();
  mapping_depth_ = options_.depth;
  if (threaded()) {
    mapping_depth_.num_threads = options_.runner.mapping_depth_threads;
    mapping_queue_ =
        std::make_unique<BoundedQueue<MappingJob>>(options_.runner.mapping_queue_frames);
    // Keyframes come a few per second: the optimisation queue never needs to push back.
    graph_queue_ = std::make_unique<BoundedQueue<GraphJob>>(1024);
    mapping_thread_ = std::thread([this] { MappingLoop(); });
    graph_thread_ = std::thread([this] { GraphLoop(); });
  }
}

System::~System() {
  if (mapping_queue_) mapping_queue_->Close();
  if (mapping_thread_.joinable()) mapping_thread_.join();
  if (graph_queue_) graph_queue_->Close();
  if (graph_thread_.joinable()) graph_thread_.join();
}

int System::num_keyframes() const {
  std::lock_guard<std::mutex> lock(graph_mutex_);
  return static_cast<int>(keyframes_.size());
}

void System::AddObserver(Observer* observer) {
  RSSLAM_CHECK(observer != nullptr);
  observers_.push_back(observer);
}

void System::Notify(const FrameResult& r) {
  RecordFrame(r);
  for (Observer* o : observers_) o->OnFrame(r);
}

void System::RecordFrame(const FrameResult& r) {
  if (!r.tracked()) return;
  FrameRecord rec;
  rec.t_s = r.t_s;
  rec.keyframe = -1;
  rec.T = r.T_w_c;
  std::lock_guard<std::mutex> lock(graph_mutex_);
  for (int i = 0; i < static_cast<int>(keyframes_.size()); ++i) {
    if (keyframes_[i]->id == r.keyframe_id) {
      rec.keyframe = i;
      // T_kf_f = S_w_kf⁻¹ T_w_c, in the keyframe's units (its scale applied to the translation).
      const Sim3 S_kf_f = keyframes_[i]->kf.S_w_kf.Inverse() * Sim3(r.T_w_c);
      rec.T = SE3(S_kf_f.so3(), S_kf_f.translation());
      break;
    }
  }
  frame_records_.push_back(rec);
}

SE3 System::WorldPose(const KeyframeSlot& slot, const SE3& T_kf_f) const {
  return (slot.kf.S_w_kf * Sim3(T_kf_f)).ToSE3();
}

Sim3 System::PoseOf(int keyframe_index) const {
  std::lock_guard<std::mutex> lock(graph_mutex_);
  return keyframes_.at(keyframe_index)->kf.S_w_kf;
}

System::KeyframeSlot* System::Slot(int keyframe_index) const {
  std::lock_guard<std::mutex> lock(graph_mutex_);
  return keyframes_.at(keyframe_index).get();
}

const TrackingReference& System::Reference(KeyframeSlot& slot) {
  if (slot.reference_dirty || !slot.reference) {
    // From the keyframe's own image pyramid: only its depth changed since the last build.
    slot.reference = std::make_shared<const TrackingReference>(TrackingReference::Build(
        slot.kf.frame.pyramid, slot.kf.depth, options_.camera, options_.reference, slot.kf.rows));
    slot.reference_dirty = false;
  }
  return *slot.reference;
}

std::shared_ptr<const System::KeyframeView> System::MakeView(KeyframeSlot& slot, bool snapshot) {
  Stopwatch watch;
  auto view = std::make_shared<KeyframeView>();
  view->id = slot.id;
  view->t_s = slot.t_s;
  view->mean_idepth = depth::MeanIdepth(slot.kf.depth);
  view->images = &slot.kf.frame.pyramid;
  if (snapshot) {
    // Threaded: the arrays the tracking reference and the keyframe decision read, copied into a
    // buffer no earlier view holds any more (no allocation in the steady state); the tracking
    // thread builds the reference from them (SyncView).
    std::shared_ptr<DepthMap> depth = SnapshotBuffer();
    const DepthMap& d = slot.kf.depth;
    depth->width = d.width;
    depth->height = d.height;
    depth->idepth = d.idepth;
    depth->idepth_var = d.idepth_var;
    depth->idepth_smoothed = d.idepth_smoothed;
    depth->valid = d.valid;
    view->depth = std::move(depth);
    stats_.times.snapshot_s += watch.ElapsedSeconds();
  } else {
    // Synchronous: the slot outlives the view's use within the frame (no ownership).
    Reference(slot);
    view->reference = slot.reference;
    view->depth =
        std::shared_ptr<const DepthMap>(std::shared_ptr<const DepthMap>(), &slot.kf.depth);
    stats_.times.view_s += watch.ElapsedSeconds();
  }
  view->parent = slot.parent;
  view->T_parent_kf = slot.T_parent_kf;
  view->idepth_scale = slot.idepth_scale;
  view->depth_updates = slot.depth_updates;
  view->rectified = slot.rectified;
  view->rows = slot.kf.rows;
  view->brightness_parent = slot.brightness_parent;
  return view;
}

std::shared_ptr<DepthMap> System::SnapshotBuffer() {
  for (const std::shared_ptr<DepthMap>& buffer : snapshot_buffers_) {
    if (buffer.use_count() == 1) {
      // Only this list holds it: every view that held it was released (and its reads happened
      // before the release's decrement, which this fence orders before the reuse).
      std::atomic_thread_fence(std::memory_order_acquire);
      return buffer;
    }
  }
  auto buffer = std::make_shared<DepthMap>();
  // Views alive at once: the published one, the tracked one and one being released; more only
  // while the tracking thread holds on to old ones (those are then not recycled).
  if (snapshot_buffers_.size() < 4) snapshot_buffers_.push_back(buffer);
  return buffer;
}

std::shared_ptr<const System::KeyframeView> System::WithReference(const KeyframeView& snapshot) {
  Stopwatch watch;
  auto view = std::make_shared<KeyframeView>(snapshot);
  view->reference = std::make_shared<const TrackingReference>(TrackingReference::Build(
      *snapshot.images, *snapshot.depth, options_.camera, options_.reference, snapshot.rows));
  stats_.times.view_s += watch.ElapsedSeconds();
  return view;
}

void System::PublishView(KeyframeSlot& slot) {
  std::shared_ptr<const KeyframeView> view = MakeView(slot, /*snapshot=*/true);
  std::lock_guard<std::mutex> lock(view_mutex_);
  published_view_ = std::move(view);
  view_cv_.notify_all();
}

void System::SyncView() {
  std::shared_ptr<const KeyframeView> next;
  if (threaded()) {
    {
      std::lock_guard<std::mutex> lock(view_mutex_);
      next = published_view_;
    }
    if (next == synced_snapshot_) return;
    synced_snapshot_ = next;
    next = WithReference(*next);
  } else {
    KeyframeSlot& slot = *keyframes_[current_];
    if (view_ && view_->id == slot.id && !slot.reference_dirty) return;
    next = MakeView(slot, /*snapshot=*/false);
  }
  if (next == view_) return;
  if (view_ && next->id != view_->id) {
    if (requested_from_ == view_->id && next->parent == view_->id) {
      // The keyframe asked for was made: the motion model moves into its frame and units
      // (lengths / s). The frame it was made from is identity in it; in the threaded runner
      // later frames may have been tracked against the parent meanwhile.
      const SE3 T_new_old = next->T_parent_kf.Inverse();
      auto to_new = [&](const SE3& T_old_x) {
        SE3 T = T_new_old * T_old_x;
        T.translation() /= next->idepth_scale;
        return T;
      };
      prev_T_kf_f_ = to_new(prev_T_kf_f_);
      last_T_kf_f_ = last_t_s_ == next->t_s ? SE3() : to_new(last_T_kf_f_);
      // The brightness guess too: against the new keyframe, the frame it was made from has
      // identity (keeping the old keyframe's pair started every frame after a keyframe change
      // off by the exposure change since the old one).
      affine_ = Compose(affine_, Inverse(next->brightness_parent));
    }
    requested_from_ = -1;
  }
  view_ = std::move(next);
}

int System::WaitForKeyframe(int from_id) {
  std::unique_lock<std::mutex> lock(view_mutex_);
  view_cv_.wait(
      lock, [&] { return published_view_->id != from_id && published_view_->parent == from_id; });
  return published_view_->id;
}

void System::WaitIdle() {
  if (!threaded()) return;
  std::unique_lock<std::mutex> lock(idle_mutex_);
  idle_cv_.wait(lock, [&] { return jobs_in_flight_ == 0; });
}

void System::JobDone(bool mapping) {
  std::lock_guard<std::mutex> lock(idle_mutex_);
  --jobs_in_flight_;
  if (mapping) --mapping_jobs_in_flight_;
  idle_cv_.notify_all();
}

void System::MappingLoop() {
  while (std::optional<MappingJob> job = mapping_queue_->Pop()) {
    try {
      MapStage(*job);
    } catch (...) {
      std::lock_guard<std::mutex> lock(idle_mutex_);
      if (!worker_error_) worker_error_ = std::current_exception();
    }
    JobDone(/*mapping=*/true);
  }
  graph_queue_->Close();  // end of stream travels on
}

void System::GraphLoop() {
  LowerThisThreadPriority(options_.runner.graph_thread_nice);
  while (std::optional<GraphJob> job = graph_queue_->Pop()) {
    try {
      GraphStage(*job);
    } catch (...) {
      std::lock_guard<std::mutex> lock(idle_mutex_);
      if (!worker_error_) worker_error_ = std::current_exception();
    }
    JobDone(/*mapping=*/false);
  }
}

FrameResult System::Initialise(int64_t index, double t_s, const ImageF& image, bool rectified,
                               const std::vector<uint8_t>& valid) {
  auto slot = std::make_unique<KeyframeSlot>();
  slot->id = num_keyframes();
  slot->t_s = t_s;
  slot->kf.frame = Frame::Build(static_cast<int>(index), t_s, image, options_.camera,
                                options_.reference.num_levels, /*gradients=*/false);
  slot->kf.depth.Reset(image.width(), image.height());
  const bool seeded = initial_depth_.has_value() && keyframes_.empty();
  if (seeded) {
    slot->kf.depth = std::move(*initial_depth_);
    initial_depth_.reset();
  } else {
    // LSD-SLAM's random initialisation: reproducible from the seed; the run-to-run variation of
    // the stability experiment (thesis eqs. 3.6–3.7) comes from here.
    depth::InitRandomDepth(options_.seed, options_.depth.init, options_.depth.stereo.min_gradient,
                           &slot->kf);
  }
  // No random depth on the rectifier's border fill (rs/invalid_region.h). Keyframes carry no
  // gradient images (the depth update computes its own), so the depth itself is dropped there.
  rs::DropInvalidDepth(valid, options_.rolling_shutter.invalid_margin_px, &slot->kf.depth);
  if (seeded && oracle_.keyframe_depth) ApplyOracleDepth(slot.get());
  // The first keyframe defines the world frame (at the last written pose after a re-init).
  slot->kf.S_w_kf = Sim3(last_T_w_c_);
  slot->rectified = rectified;
  {
    std::lock_guard<std::mutex> lock(graph_mutex_);
    keyframes_.push_back(std::move(slot));
    current_ = static_cast<int>(keyframes_.size()) - 1;
  }
  newest_in_graph_ = std::max(newest_in_graph_, current_);  // the gauge
  ++stats_.keyframes;
  view_.reset();
  requested_from_ = -1;
  if (threaded()) {
    // The other threads are idle (first frame, or WaitIdle before a re-initialisation).
    PublishView(*keyframes_[current_]);
    SyncView();
  }
  have_last_ = true;
  have_prev_ = false;
  last_T_kf_f_ = SE3();
  last_t_s_ = t_s;
  frames_since_init_ = 0;
  if (seeded) frames_since_init_ = options_.bootstrap_frames + 1;  // as after the bootstrap
  recent_costs_.clear();
  recent_T_w_c_.clear();
  RememberPose(t_s, last_T_w_c_);
  affine_ = AffineBrightness{};

  FrameResult r;
  r.index = index;
  r.t_s = t_s;
  r.state = FrameState::kInitialised;
  r.T_w_c = last_T_w_c_;
  r.keyframe_id = keyframes_[current_]->id;
  r.new_keyframe = true;
  r.good_fraction = 1.0;
  ++stats_.tracked;
  for (Observer* o : observers_) o->OnKeyframe(r.keyframe_id, t_s, keyframes_[current_]->kf.S_w_kf);
  return r;
}

SE3 System::PredictPose(double t_s) const {
  if (!have_last_) return SE3();
  if (!have_prev_ || !(last_t_s_ > prev_t_s_)) return last_T_kf_f_;
  // Constant velocity: the last inter-frame motion, scaled to this frame's time step.
  const Vec6 xi = (prev_T_kf_f_.Inverse() * last_T_kf_f_).Log();
  const double ratio = (t_s - last_t_s_) / (last_t_s_ - prev_t_s_);
  return last_T_kf_f_ * SE3::Exp(std::clamp(ratio, 0.0, 4.0) * xi);
}

void System::SetKnownMotion(std::function<SE3(double)> T_w_c_at, double plane_depth,
                            bool every_row) {
  RSSLAM_CHECK(plane_depth > 0);
  known_T_w_c_at_ = std::move(T_w_c_at);
  known_plane_depth_ = plane_depth;
  known_every_row_ = every_row;
}

void System::SetKnownDepth(std::function<ImageF(double)> z_depth_at) {
  known_z_at_ = std::move(z_depth_at);
}

void System::SetOracle(OracleInputs oracle) {
  RSSLAM_CHECK_MSG(!threaded() || !(oracle.any() || oracle.record_depth_error),
                   "the oracle experiments need the sync runner");
  RSSLAM_CHECK_MSG(
      !(oracle.keyframe_depth || oracle.depth_after_updates || oracle.velocity) || oracle.z_at,
      "the oracle's depth and velocity need the true depth");
  RSSLAM_CHECK_MSG(!(oracle.keyframe_motion || oracle.velocity) || oracle.T_w_c_at,
                   "the oracle's motion and velocity need the true motion");
  oracle_ = std::move(oracle);
  oracle_z_keyframe_ = -1;
  if (oracle_.velocity) {
    // The velocity held at the truth: a prior far stiffer than the data (σ 1e-4 unit/s, rad/s)
    // and no motion prior.
    RsSE3Tracker::Options o = AwareTrackerOptions(options_);
    o.velocity_prior_weight_v = o.velocity_prior_weight_w = 1e8;
    o.motion_prior_weight_v = o.motion_prior_weight_w = 0.0;
    oracle_tracker_ = std::make_unique<RsSE3Tracker>(o);
  }
}

const ImageF& System::OracleZ(int keyframe_id, double keyframe_t_s, bool raw) const {
  raw = raw && oracle_.raw_z_at;
  if (oracle_z_keyframe_ != keyframe_id || oracle_z_raw_ != raw) {
    oracle_z_ = raw ? oracle_.raw_z_at(keyframe_t_s) : oracle_.z_at(keyframe_t_s);
    oracle_z_raw_ = raw;
    RSSLAM_CHECK(oracle_z_.width() == options_.camera.width &&
                 oracle_z_.height() == options_.camera.height);
    oracle_z_keyframe_ = keyframe_id;
  }
  return oracle_z_;
}

void System::RecordOracleDepth(const KeyframeSlot& slot, bool final) {
  if (!oracle_.record_depth_error || !oracle_.z_at) return;
  OracleDepthRecord rec;
  rec.keyframe_id = slot.id;
  rec.t_s = slot.t_s;
  rec.final = final;
  rec.error =
      MeasureTrueDepthError(slot.kf.depth, OracleZ(slot.id, slot.t_s, slot.kf.rows.moving()));
  oracle_depth_records_.push_back(rec);
}

void System::ApplyOracleDepth(KeyframeSlot* slot) {
  if (slot->t_s > oracle_.depth_until_s) return;
  const ImageF& z = OracleZ(slot->id, slot->t_s, slot->kf.rows.moving());
  const float s = TrueDepthScale(slot->kf.depth, z);
  if (s > 0) ReplaceWithTrueDepth(z, s, &slot->kf.depth);
  slot->reference_dirty = true;
}

ImageF System::RectifyWithTrueMotion(const ImageF& raw, double t_s,
                                     std::vector<uint8_t>* valid) const {
  rs::RectifierOptions ro = options_.rolling_shutter.rectifier;
  ro.model = rs::RectifyModel::kRotationTranslation;
  const double plane_depth_m = 2.0;
  ro.plane_depth = plane_depth_m;
  rs::InverseDepthGrid grid;
  if (oracle_.z_at) grid = TrueDepthGrid(oracle_.z_at(t_s), ro.grid_step_px, plane_depth_m);
  const rs::RowWarp warp(options_.camera, options_.timing, oracle_.T_w_c_at, t_s, ro,
                         std::move(grid));
  ImageF out;
  rs::RectifyImage(raw, warp, &out, valid);
  return out;
}

ImageF System::RectifyWithKnownMotion(const ImageF& raw, double t_s, std::vector<uint8_t>* valid,
                                      const SE3* T_kf_f) const {
  rs::RectifierOptions ro = options_.rolling_shutter.rectifier;
  if (options_.rolling_shutter.mode == RollingShutterMode::kRectifyRotation) {
    ro.model = rs::RectifyModel::kRotation;
  }
  ro.plane_depth = known_plane_depth_;
  // Per-pixel depth: the keyframe gives the shape of the scene, in keyframe units; the known
  // motion is in its own units (metres for the simulator), and the map's scale in them is
  // unknown to a monocular system, so the keyframe's mean depth is put at the given plane depth.
  rs::InverseDepthGrid grid;
  if (known_z_at_ && ro.model == rs::RectifyModel::kRotationTranslation) {
    // The scene's own depth at each node (the plane where it has none).
    const ImageF z = known_z_at_(t_s);
    RSSLAM_CHECK(z.width() == options_.camera.width && z.height() == options_.camera.height);
    grid = TrueDepthGrid(z, ro.grid_step_px, known_plane_depth_);
  } else if (T_kf_f != nullptr && view_ && ro.model == rs::RectifyModel::kRotationTranslation) {
    grid =
        KeyframeDepthGrid(*T_kf_f, 1.0 / (known_plane_depth_ * std::max(1e-3f, view_->mean_idepth)),
                          options_.rolling_shutter.translation_depth);
  }
  const double t_end = t_s + options_.timing.readout_s;  // the last exposed row
  const rs::IntraFrameMotion motion(t_s, known_T_w_c_at_(t_s), t_end, known_T_w_c_at_(t_end));
  const rs::RowWarp warp =
      known_every_row_
          ? rs::RowWarp(options_.camera, options_.timing, known_T_w_c_at_, t_s, ro, std::move(grid))
          : rs::RowWarp(options_.camera, options_.timing, motion, t_s, ro, std::move(grid));
  ImageF out;
  rs::RectifyImage(raw, warp, &out, valid);
  return out;
}

rs::InverseDepthGrid System::KeyframeDepthGrid(const SE3& T_kf_f, double idepth_scale,
                                               RsTranslationDepth depth) const {
  const RollingShutterOptions& rso = options_.rolling_shutter;
  // The random initial depth of the bootstrap is no depth to rectify with.
  if (depth != RsTranslationDepth::kKeyframe || !view_ || !view_->depth ||
      frames_since_init_ < options_.bootstrap_frames) {
    return {};
  }
  rs::InverseDepthGrid grid = rs::WarpKeyframeDepthToGrid(
      *view_->depth, options_.camera, T_kf_f.Inverse(), rso.rectifier.grid_step_px, rso.depth_grid);
  if (idepth_scale != 1.0) {
    for (float& v : grid.idepth) v = static_cast<float>(v * idepth_scale);
  }
  return grid;
}

ImageF System::Rectify(const ImageF& raw, double t_s, const SE3& T_kf_f,
                       std::vector<uint8_t>* valid, double window_s) const {
  if (known_T_w_c_at_) return RectifyWithKnownMotion(raw, t_s, valid, &T_kf_f);
  const KeyframeView& view = *view_;
  const Sim3 S_w_kf = PoseOf(view.id);
  const RollingShutterOptions& rso = options_.rolling_shutter;
  const bool bootstrap = frames_since_init_ < options_.bootstrap_frames;
  // The velocity source anchors at the oldest tracked frame within a window. The poses of
  // rectified frames depend on the rectification, and a velocity over one frame interval closes
  // that loop with a gain of about t_r / (2 Δt) ≈ 0.5; during the bootstrap, when the poses come
  // from the random depth, that diverged on the simulator (the rate grew ~2.6× per frame within
  // ten frames), so the bootstrap uses a window of a few frames, which divides the gain. After
  // it a one-frame window follows the rotation bursts of hand-held motion (a four-frame window
  // lost the fast sequence in its first burst).
  if (bootstrap) {
    window_s = rso.bootstrap_velocity_window_s;
  } else if (!(window_s > 0)) {
    window_s = rso.velocity_window_s;
  }
  const StampedPose* anchor = VelocityAnchor(t_s, window_s);
  const rs::IntraFrameMotion predicted =
      (rso.motion == RsMotionSource::kVelocity && anchor != nullptr)
          ? rs::IntraFrameMotion::FromVelocity(
                anchor->t, (S_w_kf.Inverse() * Sim3(anchor->T_w_c)).ToSE3(), t_s, T_kf_f)
          : rs::IntraFrameMotion::FromKeyframe(view.t_s, t_s, T_kf_f);
  return RectifyWithMotion(raw, t_s, T_kf_f, predicted, valid);
}

ImageF System::RectifyWithMotion(const ImageF& raw, double t_s, const SE3& T_kf_f,
                                 const rs::IntraFrameMotion& predicted,
                                 std::vector<uint8_t>* valid) const {
  const KeyframeView& view = *view_;
  const RollingShutterOptions& rso = options_.rolling_shutter;
  rs::RectifierOptions ro = rso.rectifier;
  // During the bootstrap the map is the random initial depth: the tracked translation has neither
  // a meaningful direction nor scale (measured on the simulator: cosine to the true velocity
  // ≈ 0), while the rotation is already roughly right. Rectify with the rotation only until then.
  const bool bootstrap = frames_since_init_ < options_.bootstrap_frames;
  ro.model = (rso.mode == RollingShutterMode::kRectifyRotation || bootstrap)
                 ? rs::RectifyModel::kRotation
                 : rs::RectifyModel::kRotationTranslation;
  // The translation model's plane at the keyframe's mean depth (1 after normalisation), or each
  // grid node's depth from the keyframe seen from T_kf_f (RollingShutterOptions::translation_depth;
  // the plane where the keyframe has too little depth). Both in keyframe units, as the motion.
  ro.plane_depth = ro.plane_depth / std::max(1e-3f, view.mean_idepth);
  rs::InverseDepthGrid grid;
  if (ro.model == rs::RectifyModel::kRotationTranslation) {
    grid = KeyframeDepthGrid(T_kf_f, 1.0, rso.translation_depth);
  }
  const rs::RowWarp warp(options_.camera, options_.timing, predicted, t_s, ro, std::move(grid));
  ImageF out;
  rs::RectifyImage(raw, warp, &out, valid);
  return out;
}

ImageF System::RectifyForRelocalisation(const ImageF& raw, double t_s) const {
  if (known_T_w_c_at_) return RectifyWithKnownMotion(raw, t_s, nullptr);
  // The rotation rate of the last tracked frames before the loss (world frame, so no keyframe
  // is needed): rotation only, because neither the pose nor the depth of the frame is known yet.
  if (recent_T_w_c_.size() < 2) return raw;
  const StampedPose& b = recent_T_w_c_.back();
  const StampedPose* a = nullptr;
  for (const StampedPose& p : recent_T_w_c_) {
    if (p.t < b.t && b.t - p.t <= options_.rolling_shutter.velocity_window_s) {
      a = &p;
      break;
    }
  }
  if (a == nullptr) return raw;
  rs::RectifierOptions ro = options_.rolling_shutter.rectifier;
  ro.model = rs::RectifyModel::kRotation;
  const rs::IntraFrameMotion motion(a->t, a->T_w_c, b.t, b.T_w_c);
  const rs::RowWarp warp(options_.camera, options_.timing, motion, t_s, ro);
  ImageF out;
  rs::RectifyImage(raw, warp, &out);
  return out;
}

const StampedPose* System::VelocityAnchor(double t_s, double window_s) const {
  for (const StampedPose& p : recent_T_w_c_) {
    if (p.t < t_s && t_s - p.t <= window_s) return &p;
  }
  if (!recent_T_w_c_.empty() && recent_T_w_c_.back().t < t_s) return &recent_T_w_c_.back();
  return nullptr;
}

Vec6 System::PredictVelocity(double t_s, const SE3& T_kf_pred) const {
  // The same anchor as the velocity source of rectification (after the bootstrap): a window of a
  // few frames damps the tracking noise of single frame intervals.
  const StampedPose* anchor = VelocityAnchor(t_s, options_.rolling_shutter.velocity_window_s);
  if (anchor == nullptr) return Vec6::Zero();
  const SE3 T_kf_anchor = (PoseOf(view_->id).Inverse() * Sim3(anchor->T_w_c)).ToSE3();
  return VelocityBetween(anchor->t, T_kf_anchor, t_s, T_kf_pred);
}

ImageF System::RectifyWithVelocity(const ImageF& raw, double t_s, const SE3& T_kf_f,
                                   const Vec6& velocity, std::vector<uint8_t>* valid) const {
  // The tracked motion over the readout, T_kf_c(τ) = T_kf_f [Exp(τ ω) | τ v]
  // (tracking/rs_projection.h), is the two-anchor motion of rs/motion.h (SLERP on rotation, the
  // centre on a straight line) between the first and the last row. The full model (eq. 3.5) with
  // each grid node's depth from the keyframe seen from the tracked pose
  // (RollingShutterOptions::aware_translation_depth; the plane where the keyframe has too little
  // depth), or the plane at the keyframe's mean depth as rectify mode after the bootstrap. A
  // keyframe made from this image is what the raw frames are tracked against; the depth update
  // searches in it only with RsAwareDepth::kRectified (by default it searches the raw rows,
  // depth/row_stereo.h).
  rs::RectifierOptions ro = options_.rolling_shutter.rectifier;
  ro.model = rs::RectifyModel::kRotationTranslation;
  ro.plane_depth = ro.plane_depth / std::max(1e-3f, view_->mean_idepth);
  const double t_r = options_.timing.readout_s;
  const rs::IntraFrameMotion motion(t_s, T_kf_f, t_s + t_r, PoseAtRowTime(T_kf_f, velocity, t_r));
  const rs::RowWarp warp(
      options_.camera, options_.timing, motion, t_s, ro,
      KeyframeDepthGrid(T_kf_f, 1.0, options_.rolling_shutter.aware_translation_depth));
  ImageF out;
  rs::RectifyImage(raw, warp, &out, valid);
  return out;
}

RsMotionAnchor System::MotionAnchor(double t_s) const {
  const RollingShutterOptions& rso = options_.rolling_shutter;
  const StampedPose* a = VelocityAnchor(t_s, rso.aware_motion_window_s);
  if (a == nullptr) return {};
  const Sim3 S_kf_w = PoseOf(view_->id).Inverse();
  RsMotionAnchor anchor;
  anchor.T_kf_a = (S_kf_w * Sim3(a->T_w_c)).ToSE3();
  anchor.dt_s = t_s - a->t;
  // The trend's earlier frame b (RollingShutterOptions::aware_motion_trend); the target is the
  // middle of the readout, where the mean velocity over it is the velocity under constant
  // acceleration. Only without a gap in the tracked frames (both anchors inside their windows,
  // not the fallback to the last frame before): the line through means over a loss or a
  // relocalisation would extrapolate their error.
  auto inside = [](double dt, double window) { return window <= 0 || dt <= window; };
  if (rso.aware_motion_trend > 0 && rso.aware_motion_trend_fit_window_s > 0 &&
      inside(anchor.dt_s, rso.aware_motion_window_s)) {
    // The acceleration fitted to the frames of the fit window (tracking/motion_trend.h): only
    // frames already tracked, so the frame's own pose does not feed the trend.
    std::vector<double> t_fit;
    std::vector<SE3> T_kf_fit;
    for (const StampedPose& p : recent_T_w_c_) {
      if (p.t < t_s && t_s - p.t <= rso.aware_motion_trend_fit_window_s) {
        t_fit.push_back(p.t);
        T_kf_fit.push_back((S_kf_w * Sim3(p.T_w_c)).ToSE3());
      }
    }
    const std::optional<MotionAcceleration> fit = FitAcceleration(t_fit, T_kf_fit);
    const bool smooth = fit && (rso.aware_motion_trend_fit_max_rms_rad <= 0 ||
                                fit->rms_rotation_rad <= rso.aware_motion_trend_fit_max_rms_rad);
    if (!smooth) return anchor;  // the mean since the anchor
    if (rso.aware_motion_trend_fit_target) {
      anchor.accel_valid = true;
      anchor.accel_p = fit->accel_p;
      anchor.R_kf_p = fit->R_kf_p;
      anchor.target_s = 0.5 * options_.timing.readout_s;
      return anchor;
    }
    // Otherwise the fit only gates the two anchors' trend below.
  }
  if (rso.aware_motion_trend > 0 && inside(anchor.dt_s, rso.aware_motion_window_s)) {
    const StampedPose* b = VelocityAnchor(a->t, rso.aware_motion_trend_window_s);
    if (b != nullptr && inside(a->t - b->t, rso.aware_motion_trend_window_s)) {
      anchor.T_kf_b = (S_kf_w * Sim3(b->T_w_c)).ToSE3();
      anchor.dt_b_s = t_s - b->t;
      anchor.target_s = 0.5 * options_.timing.readout_s;
    }
  }
  return anchor;
}

SE3TrackingResult System::TrackAware(const TrackingReference& reference, const TrackingFrame& raw,
                                     const SE3& T_kf_pred, const RsMotionAnchor& anchor,
                                     Vec6* velocity) {
  const Vec6 nu_pred = *velocity;
  rs_tracker_.SetMaxFinalCost(CostLimit());
  RsTrackingResult r = rs_tracker_.Track(reference, raw, options_.timing, T_kf_pred, nu_pred,
                                         nu_pred, affine_, anchor);
  if (r.tracking.lost) {
    // The global-shutter recovery guesses (tracking_recovery.h) find the basin; the aware
    // tracker then refines from there. If it is lost again the global-shutter pose is kept (the
    // rolling shutter's error is smaller than a lost frame's).
    ++stats_.recovery_guesses;
    const RecoveryOutcome out = TrackWithRecovery(tracker_, reference, raw, T_kf_pred, last_T_kf_f_,
                                                  affine_, options_.recovery);
    if (!out.result.lost) {
      RsTrackingResult again = rs_tracker_.Track(reference, raw, options_.timing, out.result.T_kf_f,
                                                 nu_pred, nu_pred, out.result.affine, anchor);
      if (again.tracking.lost) {
        r.tracking = out.result;
        r.velocity = nu_pred;
      } else {
        r = std::move(again);
      }
    }
  }
  *velocity = r.velocity;
  return r.tracking;
}

AffineBrightness System::BrightnessGuess(const KeyframeSlot& slot) const {
  if (!options_.tracking.estimate_affine || !view_) return AffineBrightness{};
  // The last tracked frame against its keyframe, that against the first, the first against
  // `slot`: the exposure may have drifted far from the candidate's since it was made.
  const KeyframeSlot& from = *keyframes_[view_->id];
  return Compose(Compose(affine_, from.brightness_first), Inverse(slot.brightness_first));
}

double System::CostLimit() const {
  double limit = options_.tracking.max_final_cost;
  if (recent_costs_.empty()) return limit;
  std::vector<double> sorted(recent_costs_.begin(), recent_costs_.end());
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  return std::max(limit, options_.loss.max_cost_over_median * sorted[sorted.size() / 2]);
}

void System::RememberCost(double final_cost) {
  if (!std::isfinite(final_cost)) return;
  recent_costs_.push_back(final_cost);
  while (static_cast<int>(recent_costs_.size()) > options_.loss.cost_history_frames) {
    recent_costs_.pop_front();
  }
}

void System::RememberPose(double t_s, const SE3& T_w_c) {
  recent_T_w_c_.push_back({t_s, T_w_c});
  while (recent_T_w_c_.size() > 16) recent_T_w_c_.pop_front();
}

void System::AcceptPose(double t_s, const SE3& T_kf_f) {
  if (have_last_) {
    prev_T_kf_f_ = last_T_kf_f_;
    prev_t_s_ = last_t_s_;
    have_prev_ = true;
  }
  last_T_kf_f_ = T_kf_f;
  last_t_s_ = t_s;
  have_last_ = true;
}

void System::MakeKeyframe(const ImageF& image, double t_s, const SE3& T_kf_f,
                          const SE3TrackingResult& tracking,
                          const AffineBrightness& brightness_old_f, bool rectified,
                          const std::vector<uint8_t>& valid, const KeyframeRowMotion& rows) {
  Stopwatch watch;
  KeyframeSlot& old = *keyframes_[current_];
  const Sim3 S_w_old = PoseOf(current_);
  auto slot = std::make_unique<KeyframeSlot>();
  slot->id = static_cast<int>(keyframes_.size());  // only this stage adds keyframes
  slot->t_s = t_s;
  slot->kf.frame = Frame::Build(slot->id, t_s, image, options_.camera,
                                options_.reference.num_levels, /*gradients=*/false);
  // The rectifier's border fill is no scene: no depth there (rs/invalid_region.h).
  const int margin_px = options_.rolling_shutter.invalid_margin_px;
  slot->kf.rows = rows;  // in the old keyframe's units: MakeKeyframeDepth scales it
  slot->velocity_pending =
      rows.moving() && options_.rolling_shutter.raw_keyframe_velocity_max_dt_s > 0;
  const float s = depth::MakeKeyframeDepth(old.kf, T_kf_f.Inverse(), mapping_depth_, &slot->kf);
  rs::DropInvalidDepth(valid, margin_px, &slot->kf.depth);
  RecordOracleDepth(old, /*final=*/true);
  RecordOracleDepth(*slot, /*final=*/false);
  if (oracle_.keyframe_depth) ApplyOracleDepth(slot.get());
  slot->kf.S_w_kf = depth::ApplyIdepthScale(S_w_old * Sim3(T_kf_f), s);
  slot->parent = old.id;
  slot->T_parent_kf = T_kf_f;
  slot->idepth_scale = s;
  slot->rectified = rectified;
  slot->brightness_parent = brightness_old_f;
  slot->brightness_first = Compose(brightness_old_f, old.brightness_first);

  // Odometry edge old → new for the pose graph, weighted by the tracking Hessian (translation and
  // rotation) and a scale weight of the same order as the translation's.
  GraphJob job;
  optim::PoseGraphEdge& edge = job.odometry;
  edge.from = old.id;
  edge.to = slot->id;
  edge.S_from_to = S_w_old.Inverse() * slot->kf.S_w_kf;
  Mat7 info = Mat7::Identity();
  const Mat6 H = tracking.hessian;
  if (H.allFinite() && H.trace() > 0) {
    info.block<6, 6>(0, 0) = H / std::max(1.0, H.trace() / 6.0) * 1e4 + 1e-6 * Mat6::Identity();
    info(6, 6) = info.block<3, 3>(0, 0).trace() / 3.0;
  }
  edge.information = info;
  job.new_id = slot->id;
  job.finished_id = old.id;

  // Release the old keyframe's gradients: it is no longer refined (memory stays bounded by the
  // keyframe images and depth maps). Once only: a keyframe tracked again after a relocalisation
  // may be read by the optimisation thread meanwhile.
  if (!old.retired) old.kf.frame.ReleaseGradients();
  old.retired = true;
  if (!old.reference_dirty) job.finished_reference = old.reference;
  // ... and its tracking reference (8 floats per semi-dense point and level): only the current
  // keyframe is tracked against, and relocalisation rebuilds a candidate's reference on demand.
  old.reference.reset();
  KeyframeSlot* made = slot.get();
  {
    std::lock_guard<std::mutex> lock(graph_mutex_);
    keyframes_.push_back(std::move(slot));
    current_ = static_cast<int>(keyframes_.size()) - 1;
  }
  ++stats_.keyframes;
  stats_.times.keyframe_s += watch.ElapsedSeconds();
  // The old keyframe's depth is final now: its constraints, then (maybe) a graph solve that
  // moves keyframe world poses, the new one's with them. Poses relative to the current keyframe
  // (T_kf_f, the motion model) stay valid; the tracking stage moves its motion model into the
  // new keyframe when it sees it (SyncView).
  if (threaded()) {
    PublishView(*made);
    {
      std::lock_guard<std::mutex> lock(idle_mutex_);
      ++jobs_in_flight_;
    }
    graph_queue_->Push(job);
  } else {
    GraphStage(job);
  }
  const Sim3 S_w_made = PoseOf(made->id);
  for (Observer* o : observers_) o->OnKeyframe(made->id, t_s, S_w_made);
}

bool System::TryRelocalise(int64_t index, double t_s, const ImageF& image, FrameResult* result) {
  // Candidates: keyframes nearest (camera centre) to the last written pose.
  std::vector<std::pair<double, int>> order;
  for (int i = 0; i < static_cast<int>(keyframes_.size()); ++i) {
    const double d = (keyframes_[i]->kf.S_w_kf.translation() - last_T_w_c_.translation()).norm();
    order.emplace_back(d, i);
  }
  std::sort(order.begin(), order.end());
  const int n = std::min<int>(order.size(), options_.relocalisation.max_candidates);
  tracker_.SetMaxFinalCost(CostLimit());
  const TrackingFrame frame = TrackingFrame::Build(
      image, options_.camera, options_.reference.num_levels, options_.tracking.finest_level);
  for (int c = 0; c < n; ++c) {
    const int i = order[c].second;
    KeyframeSlot& slot = *keyframes_[i];
    const Sim3 S_kf_f = slot.kf.S_w_kf.Inverse() * Sim3(last_T_w_c_);
    SE3 guess(S_kf_f.so3(), S_kf_f.translation());
    SE3 previous = guess;
    if (view_ && slot.id == view_->id && have_last_) {
      // The keyframe lost against: the motion model still knows where the camera was heading.
      guess = PredictPose(t_s);
      previous = last_T_kf_f_;
    }
    const RecoveryOutcome out = TrackWithRecovery(tracker_, Reference(slot), frame, guess, previous,
                                                  BrightnessGuess(slot), options_.recovery);
    if (out.result.lost) continue;
    if (options_.tracking.estimate_affine) affine_ = out.result.affine;
    current_ = i;  // the other stages are idle here (WaitIdle)
    if (threaded()) {
      PublishView(slot);
    }
    view_.reset();
    requested_from_ = -1;
    SyncView();
    have_last_ = false;
    have_prev_ = false;
    AcceptPose(t_s, out.result.T_kf_f);
    result->state = FrameState::kRelocalised;
    result->T_w_c = WorldPose(slot, out.result.T_kf_f);
    result->keyframe_id = slot.id;
    result->good_fraction = out.result.good_fraction;
    result->final_cost = out.result.final_cost;
    result->residual_to_contrast = out.result.residual_to_contrast;
    result->loss_reason.clear();
    last_T_w_c_ = result->T_w_c;
    RememberPose(t_s, result->T_w_c);
    ++stats_.relocalised;
    // The other candidates' references were built for this search only (they are kept while
    // the search goes on, frame after frame, but not once it has succeeded).
    for (int k = 0; k < n; ++k) {
      if (order[k].second != i) keyframes_[order[k].second]->reference.reset();
    }
    (void)index;
    return true;
  }
  return false;
}

FrameResult System::Feed(int64_t index, double t_s, const ImageF& image) {
  RSSLAM_CHECK(!finished_);
  MappingJob job;
  FrameResult r = TrackStage(index, t_s, image, &job);
  if (held_job_) {
    // Before this frame's own job, which may make a keyframe.
    std::unique_ptr<MappingJob> held = std::move(held_job_);
    RerectifyHeldJob(held.get(), r);
    DispatchJob(std::move(*held), nullptr);
  }
  if (job.valid && !job.delayed_raw.empty()) {
    held_job_ = std::make_unique<MappingJob>(std::move(job));
  } else {
    DispatchJob(std::move(job), &r);
  }
  Notify(r);
  return r;
}

void System::RerectifyHeldJob(MappingJob* job, const FrameResult& next) {
  const ImageF raw = std::move(job->delayed_raw);
  job->delayed_raw = ImageF();
  if (next.state != FrameState::kTracked || !view_ || view_->id != job->keyframe_id ||
      next.keyframe_id != job->keyframe_id || !(next.t_s > job->t_s)) {
    return;
  }
  if (job->next_velocity) {
    ApplyNextFrameVelocity(raw, next, job);
    return;
  }
  Stopwatch watch;
  const SE3 T_kf_next = (PoseOf(job->keyframe_id).Inverse() * Sim3(next.T_w_c)).ToSE3();
  // The two tracked poses bracket the readout (t_r < 1/f): the motion between them is centred
  // near the readout's middle, where the window's velocity lags by about half the window.
  const rs::IntraFrameMotion motion(job->t_s, job->T_kf_f, next.t_s, T_kf_next);
  std::vector<uint8_t> valid;
  const ImageF processed = RectifyWithMotion(raw, job->t_s, job->T_kf_f, motion, &valid);
  stats_.times.rectify_s += watch.ElapsedSeconds();
  watch.Restart();
  job->frame = Frame::Build(static_cast<int>(job->index), job->t_s, processed, options_.camera,
                            options_.reference.num_levels);
  if (options_.rolling_shutter.suppress_invalid) {
    rs::SuppressInvalidPixels(valid, options_.rolling_shutter.invalid_margin_px, &job->frame);
  }
  stats_.times.track_s += watch.ElapsedSeconds();
  ++stats_.depth_rerectified;
  last_rerectified_ = processed;
}

void System::ApplyNextFrameVelocity(const ImageF& raw, const FrameResult& next, MappingJob* job) {
  const double dt = next.t_s - job->t_s;
  if (!have_last_ || !(dt <= options_.rolling_shutter.aware_next_velocity_max_dt_s)) return;
  if (job->new_keyframe ? !options_.rolling_shutter.aware_next_velocity_keyframes
                        : !options_.rolling_shutter.aware_next_velocity_depth) {
    return;
  }
  Stopwatch watch;
  // The motion model's last pose is the next frame's, in the job's keyframe (checked by the
  // caller: the view has not changed since).
  const MidReadoutMotion motion = MidReadoutVelocity(job->T_kf_f, job->velocity, last_T_kf_f_,
                                                     next.velocity, dt, options_.timing.readout_s);
  const Vec6& velocity = motion.velocity;
  job->T_kf_f = motion.T_ref_f;
  job->velocity = velocity;
  const bool oracle_image = oracle_.keyframe_image_at || oracle_.keyframe_motion;
  if (job->new_keyframe && !oracle_image) {
    std::vector<uint8_t> valid;
    job->image = RectifyWithVelocity(raw, job->t_s, job->T_kf_f, velocity, &valid);
    job->rect_valid =
        options_.rolling_shutter.suppress_invalid ? std::move(valid) : std::vector<uint8_t>();
  } else if (!job->new_keyframe && !job->raw_rows) {
    // The depth update searches the rectified frame: rectified again with this velocity.
    std::vector<uint8_t> valid;
    const ImageF processed = RectifyWithVelocity(raw, job->t_s, job->T_kf_f, velocity, &valid);
    job->frame = Frame::Build(static_cast<int>(job->index), job->t_s, processed, options_.camera,
                              options_.reference.num_levels);
    if (options_.rolling_shutter.suppress_invalid) {
      rs::SuppressInvalidPixels(valid, options_.rolling_shutter.invalid_margin_px, &job->frame);
    }
  }
  stats_.times.rectify_s += watch.ElapsedSeconds();
  ++stats_.depth_rerectified;
}

void System::DispatchJob(MappingJob job, FrameResult* r) {
  if (job.valid && !threaded()) {
    const int keyframe_id = MapStage(job);
    if (job.new_keyframe && r != nullptr) r->keyframe_id = keyframe_id;
  } else if (job.valid) {
    {
      std::lock_guard<std::mutex> lock(idle_mutex_);
      ++jobs_in_flight_;
      ++mapping_jobs_in_flight_;
    }
    // When mapping falls behind, the oldest queued depth update makes room (the newer frame
    // replaces it: similar views, a longer baseline). A new-keyframe request is never dropped,
    // and neither are the bootstrap's updates: the random initial depth needs every frame to
    // converge, so there tracking waits for mapping.
    const bool request = job.new_keyframe;
    int evicted = 0;
    const bool queued = mapping_queue_->PushEvicting(
        std::move(job), [](const MappingJob& j) { return j.droppable; }, &evicted);
    for (int i = 0; i < evicted + (queued ? 0 : 1); ++i) JobDone(/*mapping=*/true);
    stats_.depth_dropped_queue_full += evicted;
    // Tracking waits for a keyframe it asked for (the queued updates and the propagation, tens of
    // milliseconds every few dozen frames): frames tracked on against the old keyframe, already
    // at the edge of its usable view, lost track on the medium preset.
    if (request) {
      const int made = WaitForKeyframe(view_->id);  // as the synchronous runner
      if (r != nullptr) r->keyframe_id = made;
    }
    // Bounded staleness: the next frame is tracked against a map at most this many depth
    // updates old (RunnerOptions::max_mapping_lag_frames), none during the bootstrap
    // (RunnerOptions::lockstep_bootstrap).
    const bool bootstrap = frames_since_init_ <= options_.bootstrap_frames;
    const int max_lag = bootstrap && options_.runner.lockstep_bootstrap
                            ? 0
                            : options_.runner.max_mapping_lag_frames;
    if (max_lag >= 0) {
      std::unique_lock<std::mutex> lock(idle_mutex_);
      idle_cv_.wait(lock, [&] { return mapping_jobs_in_flight_ <= max_lag; });
    }
  }
}

FrameResult System::TrackStage(int64_t index, double t_s, const ImageF& image, MappingJob* job) {
  ++stats_.frames;
  FrameResult r;
  r.index = index;
  r.t_s = t_s;
  if (image.width() != options_.camera.width || image.height() != options_.camera.height ||
      !(t_s > last_fed_t_s_)) {
    ++stats_.rejected_frames;
    ++stats_.lost;
    r.state = FrameState::kLost;
    r.loss_reason = !(t_s > last_fed_t_s_) ? "timestamp not increasing" : "wrong image size";
    return r;
  }
  last_fed_t_s_ = t_s;
  // The rectifier's mask when its invalid pixels are kept out of tracking and depth
  // (RollingShutterOptions::suppress_invalid); empty: every pixel counts as scene.
  const auto MaskIfUsed = [this](const std::vector<uint8_t>& valid) {
    return options_.rolling_shutter.suppress_invalid ? valid : std::vector<uint8_t>();
  };
  // Tracking drops the rectifier's border fill (non-finite there, rs/invalid_region.h).
  const auto BuildTrackingFrame = [&](const Frame& f, const std::vector<uint8_t>& valid) {
    const int level = options_.tracking.finest_level;
    if (!options_.rolling_shutter.suppress_invalid || valid.empty()) {
      return TrackingFrame::Build(f, level);
    }
    return TrackingFrame::Build(rs::FrameForTracking(f, valid), level);
  };
  // One pyramid and gradients per processed image, shared by tracking and the depth update; the
  // rectifier's border fill gets no gradient when it is suppressed.
  const auto BuildFrame = [&](const ImageF& processed, const std::vector<uint8_t>& valid) {
    Frame f = Frame::Build(static_cast<int>(index), t_s, processed, options_.camera,
                           options_.reference.num_levels);
    rs::SuppressInvalidPixels(MaskIfUsed(valid), options_.rolling_shutter.invalid_margin_px, &f);
    return f;
  };

  const bool have_map = view_ != nullptr || num_keyframes() > 0;
  if (TexturedFraction(image, options_.depth.stereo.min_gradient) <
      options_.min_textured_fraction) {
    ++stats_.lost;
    // Only a frame after a map exists makes the next one relocalise.
    if (have_map) ++consecutive_lost_;
    r.state = FrameState::kLost;
    r.loss_reason = "no texture";
    return r;
  }

  if (!have_map) {
    // With a known motion the first keyframe is rectified too: an unrectified first keyframe
    // against rectified frames bends the map the whole run grows from (fast preset, known motion:
    // ATE 0.32 m with 55 of 150 frames lost with it raw, 0.054 m and none lost rectified).
    const bool rectify_first = known_T_w_c_at_ &&
                               options_.rolling_shutter.mode != RollingShutterMode::kOff &&
                               !options_.timing.is_global_shutter();
    std::vector<uint8_t> valid;
    const ImageF first = rectify_first ? RectifyWithKnownMotion(image, t_s, &valid) : image;
    last_image_ = first;
    r = Initialise(index, t_s, first, rectify_first, MaskIfUsed(valid));
    last_T_w_c_ = r.T_w_c;
    return r;
  }

  // Rolling-shutter treatment active for this frame (after the bootstrap unless asked for during
  // it). Aware mode tracks the raw frame with the aware tracker and rectifies it afterwards with
  // the tracked motion (with a known motion it rectifies with that, as rectify mode); the other
  // modes rectify with the predicted motion before tracking.
  const bool rs_active = options_.rolling_shutter.mode != RollingShutterMode::kOff &&
                         !options_.timing.is_global_shutter() &&
                         (options_.rolling_shutter.rectify_during_bootstrap || known_T_w_c_at_ ||
                          frames_since_init_ >= options_.bootstrap_frames);
  const bool aware =
      rs_active && options_.rolling_shutter.mode == RollingShutterMode::kAware && !known_T_w_c_at_;
  const bool rectify = rs_active && !aware;

  // Lost before: relocalise first (against nearby keyframes), with the other stages idle.
  if (consecutive_lost_ > 0) {
    WaitIdle();
    SyncView();
    Stopwatch watch;
    // The keyframes are rectified: the raw frame is rectified too, as well as the motion before
    // the loss tells (RollingShutterOptions::rectify_relocalisation).
    const ImageF reloc_image = rectify && options_.rolling_shutter.rectify_relocalisation
                                   ? RectifyForRelocalisation(image, t_s)
                                   : image;
    stats_.times.rectify_s += watch.ElapsedSeconds();
    watch.Restart();
    const bool ok = TryRelocalise(index, t_s, reloc_image, &r);
    stats_.times.track_s += watch.ElapsedSeconds();
    if (!ok) {
      ++consecutive_lost_;
      ++stats_.lost;
      r.state = FrameState::kLost;
      r.loss_reason = "relocalisation failed";
      return r;
    }
    consecutive_lost_ = 0;
    ++stats_.tracked;
    last_image_ = reloc_image;
    return r;
  }

  SyncView();
  const KeyframeView& view = *view_;
  const SE3 T_kf_pred = PredictPose(t_s);
  tracker_.SetMaxFinalCost(CostLimit());
  Stopwatch watch;
  std::vector<uint8_t> valid;  // the rectifier's mask (rs/invalid_region.h)
  const TrackingReference& reference = *view.reference;
  ImageF processed;
  Frame frame;
  SE3TrackingResult tracking;
  // Aware mode: the tracked velocity, for a depth update in the raw frame.
  const bool raw_rows_depth = aware && options_.rolling_shutter.aware_depth == RsAwareDepth::kRows;
  // Aware mode: new keyframes keep the raw image and the tracked velocity.
  const bool raw_keyframes =
      aware && options_.rolling_shutter.aware_keyframe == RsAwareKeyframe::kRaw;
  Vec6 aware_velocity = Vec6::Zero();
  if (aware) {
    const TrackingFrame raw = TrackingFrame::Build(
        image, options_.camera, options_.reference.num_levels, options_.tracking.finest_level);
    Vec6 velocity = PredictVelocity(t_s, T_kf_pred);
    // SetOracle's velocity: the true one, in keyframe units (lengths are metres / s,
    // TrueDepthScale), held by a stiff prior while the pose is tracked.
    const float oracle_s =
        oracle_.velocity
            ? TrueDepthScale(*view.depth, OracleZ(view.id, view.t_s, view.rows.moving()))
            : 0.0f;
    if (oracle_s > 0) {
      velocity = TrueReadoutVelocity(oracle_.T_w_c_at, t_s, options_.timing.readout_s, oracle_s);
      oracle_tracker_->SetMaxFinalCost(CostLimit());
      const RsTrackingResult pinned = oracle_tracker_->Track(
          reference, raw, options_.timing, T_kf_pred, velocity, velocity, affine_, {});
      tracking = pinned.tracking;
    }
    if (oracle_s <= 0 || tracking.lost) {
      tracking = TrackAware(reference, raw, T_kf_pred, MotionAnchor(t_s), &velocity);
    }
    aware_velocity = velocity;
    stats_.times.track_s += watch.ElapsedSeconds();
    if (!tracking.lost && raw_keyframes && raw_rows_depth) {
      // Raw keyframes and the raw-rows depth update: nothing needs a rectified image.
      processed = image;
    } else if (!tracking.lost) {
      // Depth and keyframes work on global-shutter geometry: the frame rectified with the
      // tracked pose and velocity (its pyramid is the depth update's).
      watch.Restart();
      processed = RectifyWithVelocity(image, t_s, tracking.T_kf_f, velocity, &valid);
      stats_.times.rectify_s += watch.ElapsedSeconds();
      watch.Restart();
      // The raw frame's depth update needs no pyramid of the rectified one.
      if (!raw_rows_depth) frame = BuildFrame(processed, valid);
      stats_.times.track_s += watch.ElapsedSeconds();
    }
  } else {
    processed = rectify ? Rectify(image, t_s, T_kf_pred, &valid) : image;
    stats_.times.rectify_s += watch.ElapsedSeconds();

    watch.Restart();
    frame = BuildFrame(processed, valid);
    const TrackingFrame tframe = BuildTrackingFrame(frame, valid);
    const RecoveryOutcome outcome = TrackWithRecovery(tracker_, reference, tframe, T_kf_pred,
                                                      last_T_kf_f_, affine_, options_.recovery);
    if (outcome.guess_index != 0) ++stats_.recovery_guesses;
    tracking = outcome.result;
    stats_.times.track_s += watch.ElapsedSeconds();
  }

  // Track → rectify with the tracked pose → track again (beyond the thesis' single pass).
  if (rectify && !tracking.lost) {
    for (int it = 0; it < options_.rolling_shutter.extra_iterations; ++it) {
      watch.Restart();
      processed = Rectify(image, t_s, tracking.T_kf_f, &valid,
                          options_.rolling_shutter.extra_pass_velocity_window_s);
      stats_.times.rectify_s += watch.ElapsedSeconds();
      watch.Restart();
      frame = BuildFrame(processed, valid);
      const TrackingFrame tframe = BuildTrackingFrame(frame, valid);
      extra_pass_tracker_.SetMaxFinalCost(CostLimit());
      SE3TrackingResult again =
          extra_pass_tracker_.Track(reference, tframe, tracking.T_kf_f, tracking.affine);
      stats_.times.track_s += watch.ElapsedSeconds();
      if (again.lost) break;
      tracking = again;
    }
  }

  ++frames_since_init_;
  // During the bootstrap the random initial depth is still converging: only divergence counts.
  const bool bootstrap = frames_since_init_ <= options_.bootstrap_frames;
  const bool lost = tracking.lost && (!bootstrap || tracking.loss == TrackingLoss::kDiverged);
  r.good_fraction = tracking.good_fraction;
  r.final_cost = tracking.final_cost;
  r.residual_to_contrast = tracking.residual_to_contrast;
  r.velocity = aware_velocity;
  r.keyframe_id = view.id;
  if (lost && bootstrap && num_keyframes() == 1) {
    // The random initial depth has not converged and tracking diverged: start again from this
    // frame (a new random map at the last written pose) instead of staying lost for good.
    // Frames written so far keep their poses; the new map starts at the last written pose.
    WaitIdle();
    for (FrameRecord& rec : frame_records_) {
      if (rec.keyframe >= 0) {
        rec.T = WorldPose(*keyframes_[rec.keyframe], rec.T);
        rec.keyframe = -1;
      }
    }
    {
      std::lock_guard<std::mutex> lock(graph_mutex_);
      keyframes_.clear();
    }
    edges_.clear();
    newest_in_graph_ = -1;
    stats_.keyframes = 0;
    ++stats_.reinitialisations;
    // With a known motion the new first keyframe is rectified, as the first one was.
    const bool rectify_first = rectify && known_T_w_c_at_;
    std::vector<uint8_t> first_valid;
    const ImageF first = rectify_first ? RectifyWithKnownMotion(image, t_s, &first_valid) : image;
    last_image_ = first;
    r = Initialise(index, t_s, first, rectify_first, MaskIfUsed(first_valid));
    last_T_w_c_ = r.T_w_c;
    return r;
  }
  if (lost) {
    ++stats_.lost;
    ++consecutive_lost_;
    r.state = FrameState::kLost;
    r.loss_reason = ToString(tracking.loss);
    return r;
  }

  const SE3 T_kf_f = tracking.T_kf_f;
  RememberCost(tracking.final_cost);
  if (options_.tracking.estimate_affine) affine_ = tracking.affine;
  AcceptPose(t_s, T_kf_f);
  r.state = FrameState::kTracked;
  r.T_w_c = (PoseOf(view.id) * Sim3(T_kf_f)).ToSE3();
  last_T_w_c_ = r.T_w_c;
  last_image_ = processed;
  ++stats_.tracked;
  RememberPose(t_s, r.T_w_c);

  // Keyframe choice (weighted distance and usage) or a depth refinement. While a requested
  // keyframe is being made (threaded), frames refine it instead (MapStage re-expresses them).
  const SE3 T_f_kf = T_kf_f.Inverse();
  const float usage = depth::PointUsage(*view.depth, options_.camera, T_f_kf);
  // During the bootstrap a keyframe may replace the first one once its random depth has been
  // refined by a few frames: fast motion leaves the first keyframe's view before the bootstrap
  // ends (fast preset: 60° in 20 frames, usage 0.2), and a keyframe propagated from what is
  // left of it is too sparse to track.
  const bool may_change =
      !bootstrap || (view.depth_updates >= options_.bootstrap_keyframe_updates &&
                     usage < options_.bootstrap_keyframe_max_usage);
  // The first rectified frame after the bootstrap replaces a keyframe whose image is raw:
  // rectified frames tracked against and refining a raw keyframe mix two image geometries
  // (slow preset, keyframe source: ATE 0.267 → 0.161 m; velocity 0.040 → 0.037 m).
  const bool raw_keyframe = (rectify || aware) && !view.rectified && !bootstrap &&
                            options_.rolling_shutter.new_keyframe_when_rectification_starts;
  job->valid = true;
  job->new_keyframe =
      requested_from_ < 0 &&
      (raw_keyframe ||
       (may_change && depth::NeedNewKeyframe(T_f_kf, view.mean_idepth, usage, options_.keyframes)));
  job->index = index;
  job->t_s = t_s;
  job->keyframe_id = view.id;
  job->T_kf_f = T_kf_f;
  job->affine = tracking.affine;
  job->frame = std::move(frame);
  job->raw_rows = raw_rows_depth;
  if (raw_rows_depth) job->raw_image = image;
  if (aware) job->velocity = aware_velocity;
  job->raw_keyframe = raw_keyframes;
  job->droppable = !bootstrap && !job->new_keyframe;
  job->rectified = rectify || aware;
  if (options_.rolling_shutter.delayed_depth_rectification && rectify && !known_T_w_c_at_ &&
      job->droppable) {
    job->delayed_raw = image;
  }
  // RollingShutterOptions::aware_next_velocity: the job waits for the next frame's pose.
  if (options_.rolling_shutter.aware_next_velocity && aware && !raw_keyframes) {
    job->delayed_raw = image;
    job->next_velocity = true;
  }
  if (job->new_keyframe) {
    job->tracking = tracking;
    job->image = raw_keyframes ? image : std::move(processed);
    job->rect_valid = raw_keyframes ? std::vector<uint8_t>() : MaskIfUsed(valid);
    if (oracle_.keyframe_image_at) {
      job->image = oracle_.keyframe_image_at(t_s);
      job->rect_valid.clear();
    } else if (oracle_.keyframe_motion && aware && !raw_keyframes) {
      std::vector<uint8_t> true_valid;
      job->image = RectifyWithTrueMotion(image, t_s, &true_valid);
      job->rect_valid = MaskIfUsed(true_valid);
    }
    requested_from_ = view.id;
    r.new_keyframe = true;
  }
  return r;
}

void System::RefineKeyframeVelocity(const SE3& T_kf_f, double t_s, KeyframeSlot* slot) {
  const double dt = t_s - slot->t_s;
  if (!(dt > 0)) return;
  slot->velocity_pending = false;
  if (dt > options_.rolling_shutter.raw_keyframe_velocity_max_dt_s) return;
  // The motion from the keyframe's first row to the next frame's, T_kf_f = [R | t] over dt, in
  // the model T_kf_row(τ) = [Exp(τ ω) | τ v] (map/keyframe_rows.h, R1): ν = (t / dt, Log R / dt).
  // Its interval [0, dt] is centred within half a row-interval of the readout's [0, t_r], so it
  // is the readout's mean velocity but for the acceleration's share over (dt − t_r) / 2, while
  // the tracked velocity comes from one readout's rows (and a prior over earlier frames, which
  // lags the bursts). The keyframe's (pixel, inverse depth) pairs are kept: on smooth surfaces
  // the row cameras' corrected rays find about the same inverse depth (the depth updates then
  // refine it).
  slot->kf.rows.velocity << T_kf_f.translation() / dt, T_kf_f.so3().Log() / dt;
  slot->reference_dirty = true;
}

int System::MapStage(MappingJob& job) {
  KeyframeSlot& slot = *keyframes_[current_];
  SE3 T_kf_f = job.T_kf_f;
  if (job.keyframe_id != slot.id) {
    // Threaded: tracked against the keyframe this one was made from, before tracking saw it.
    if (job.keyframe_id != slot.parent) {
      ++stats_.depth_dropped_stale;
      return slot.id;
    }
    T_kf_f = slot.T_parent_kf.Inverse() * T_kf_f;
    T_kf_f.translation() /= slot.idepth_scale;
    // The velocity is in the frame's own coordinates: only its length unit changes.
    job.velocity.head<3>() /= slot.idepth_scale;
    job.affine = Compose(job.affine, Inverse(slot.brightness_parent));
  }
  if (slot.velocity_pending && !slot.retired) RefineKeyframeVelocity(T_kf_f, job.t_s, &slot);
  if (job.new_keyframe) {
    KeyframeRowMotion rows;
    if (job.raw_keyframe) rows = {job.velocity, options_.timing};
    MakeKeyframe(job.image, job.t_s, T_kf_f, job.tracking, job.affine, job.rectified,
                 job.rect_valid, rows);
    return keyframes_[current_]->id;
  }
  if (slot.retired) {
    // Tracked again after a relocalisation: its depth is final (its gradients were released, and
    // in the threaded runner the optimisation thread may be reading it). Refining it would need
    // the gradients back; the next keyframe made from it gets the new frames' depth instead.
    ++stats_.depth_dropped_stale;
    return slot.id;
  }
  Stopwatch watch;
  const depth::StereoBrightness brightness{static_cast<float>(job.affine.a),
                                           static_cast<float>(job.affine.b)};
  const depth::UpdateStats us =
      job.raw_rows
          ? depth::UpdateDepthRows(job.raw_image, {T_kf_f, job.velocity, options_.timing},
                                   mapping_depth_, &slot.kf, brightness)
          : depth::UpdateDepth(job.frame, T_kf_f.Inverse(), mapping_depth_, &slot.kf, brightness);
  stats_.times.depth_s += watch.ElapsedSeconds();  // the view: view_s, snapshot_s
  if (us.skipped_no_baseline) {
    ++stats_.depth_skipped;
  } else {
    ++stats_.depth_updates;
    ++slot.depth_updates;
    slot.reference_dirty = true;
    if (oracle_.depth_after_updates) ApplyOracleDepth(&slot);
    // A view after every update: tracking then tracks against depth at most one update older
    // than the synchronous runner's. (Skipping the view while the next update waited, when a
    // tracking reference cost ~10× what it costs now, left frames two or three updates behind:
    // on TUM fr3_teddy, first 200 frames, 3 of 5 threaded runs then lost a frame late on a
    // keyframe, ATE 0.13–0.16 m; with a view per update 5 of 5 gave 0.055 m and none lost,
    // sync 0.051 m.)
    if (threaded()) PublishView(slot);
  }
  return slot.id;
}

void System::GraphStage(const GraphJob& job) {
  KeyframeSlot* made = Slot(job.new_id);
  made->odometry_edge = static_cast<int>(edges_.size());
  edges_.push_back(job.odometry);
  ++stats_.graph_edges;
  newest_in_graph_ = std::max(newest_in_graph_, job.new_id);
  FinishKeyframe(*Slot(job.finished_id), job.finished_reference);
}

void System::OptimiseGraph() {
  if (edges_.empty()) return;
  Stopwatch watch;
  // The keyframes the graph knows; the threaded mapping stage may add newer ones meanwhile.
  std::map<int, Sim3> poses;
  int gauge = 0;
  {
    std::lock_guard<std::mutex> lock(graph_mutex_);
    for (const auto& slot : keyframes_) {
      if (slot->id <= newest_in_graph_) poses[slot->id] = slot->kf.S_w_kf;
    }
    gauge = keyframes_.front()->id;
  }
  const optim::PoseGraphSummary summary =
      optim::OptimisePoseGraph(edges_, {gauge}, options_.pose_graph, &poses);
  if (summary.usable) {
    std::lock_guard<std::mutex> lock(graph_mutex_);
    std::map<int, Sim3> before;  // poses before this update
    for (auto& slot : keyframes_) {
      before[slot->id] = slot->kf.S_w_kf;
      if (slot->id <= newest_in_graph_) {
        slot->kf.S_w_kf = poses[slot->id];
      } else if (before.count(slot->parent)) {
        // Made during the solve: keeps its pose relative to its parent.
        slot->kf.S_w_kf = keyframes_[slot->parent]->kf.S_w_kf *
                          (before[slot->parent].Inverse() * slot->kf.S_w_kf);
      }
    }
  }
  ++stats_.graph_optimisations;
  finished_since_optimisation_ = 0;
  stats_.times.graph_s += watch.ElapsedSeconds();
}

Trajectory System::FrameTrajectory() const {
  Trajectory out;
  out.reserve(frame_records_.size());
  std::lock_guard<std::mutex> lock(graph_mutex_);
  for (const FrameRecord& rec : frame_records_) {
    out.push_back(
        {rec.t_s, rec.keyframe >= 0 ? WorldPose(*keyframes_[rec.keyframe], rec.T) : rec.T});
  }
  return out;
}

void System::AddConstraint(KeyframeSlot& a, KeyframeSlot& b, const loop::KeyframeAlignmentData& db,
                           bool to_parent, bool* loop_closed) {
  const loop::ConstraintOptions& co = options_.loop.constraints;
  // Kept for a few recent keyframes only: keeping these for every keyframe would double the
  // map's memory.
  const std::shared_ptr<const loop::KeyframeAlignmentData> da_ptr = AlignmentData(a);
  const loop::KeyframeAlignmentData& da = *da_ptr;
  const Sim3 guess = PoseOf(a.id).Inverse() * PoseOf(b.id);  // from the current graph
  // Far apart in the graph: its relative scale may have drifted beyond the alignment's basin.
  const bool far = std::abs(a.id - b.id) > options_.loop.min_loop_id_gap;
  const loop::Sim3Constraint c = loop::ComputeConstraint(a.id, da, b.id, db, guess, co, far);
  if (!c.accepted) {
    ++stats_.rejected_constraints;
    return;
  }
  ++stats_.sim3_constraints;
  if (to_parent && b.odometry_edge >= 0 && !options_.loop.keep_odometry_edge) {
    edges_[b.odometry_edge] = c.edge;  // replaces the odometry edge parent → b
  } else {
    edges_.push_back(c.edge);
    ++stats_.graph_edges;
  }
  if (far) {
    ++stats_.loop_constraints;
    *loop_closed = true;
  }
}

std::shared_ptr<const loop::KeyframeAlignmentData> System::AlignmentData(
    const KeyframeSlot& slot, std::shared_ptr<const TrackingReference> reference) {
  for (auto it = alignment_cache_.begin(); it != alignment_cache_.end(); ++it) {
    if (it->first != slot.id) continue;
    auto data = it->second;
    alignment_cache_.erase(it);
    alignment_cache_.emplace_back(slot.id, data);
    return data;
  }
  std::shared_ptr<const loop::KeyframeAlignmentData> data;
  if (slot.kf.rows.moving()) {
    // A raw keyframe is aligned as its global-shutter twin (global_shutter_keyframe.h): the
    // Sim(3) alignment sees the current keyframe's image with one pose.
    GlobalShutterTwinOptions to;
    to.rectifier = options_.rolling_shutter.rectifier;
    to.depth_grid = options_.rolling_shutter.depth_grid;
    to.propagate = options_.depth.propagate;
    to.invalid_margin_px = options_.rolling_shutter.invalid_margin_px;
    to.num_levels = options_.reference.num_levels;
    data = std::make_shared<const loop::KeyframeAlignmentData>(loop::BuildAlignmentData(
        GlobalShutterTwin(slot.kf, options_.camera, to), options_.camera, options_.reference,
        options_.loop.constraints.tracker.finest_level));
  } else {
    data = std::make_shared<const loop::KeyframeAlignmentData>(loop::BuildAlignmentData(
        slot.kf, options_.camera, options_.reference,
        options_.loop.constraints.tracker.finest_level, std::move(reference)));
  }
  const int capacity = options_.loop.alignment_cache_keyframes;
  if (capacity > 0) {
    if (static_cast<int>(alignment_cache_.size()) >= capacity) alignment_cache_.pop_front();
    alignment_cache_.emplace_back(slot.id, data);
  }
  return data;
}

void System::FinishKeyframe(KeyframeSlot& slot,
                            std::shared_ptr<const TrackingReference> reference) {
  if (!options_.loop.enabled || slot.finished) return;
  slot.finished = true;
  Stopwatch watch;
  bool loop_closed = false;
  const std::shared_ptr<const loop::KeyframeAlignmentData> data_ptr =
      AlignmentData(slot, std::move(reference));
  const loop::KeyframeAlignmentData& data = *data_ptr;
  const int parent_index = slot.parent;  // ids are indices into keyframes_
  if (parent_index >= 0) AddConstraint(*Slot(parent_index), slot, data, true, &loop_closed);
  // Candidates among the other finished keyframes, by the graph's current poses.
  std::vector<loop::KeyframePose> poses;
  Sim3 S_w_slot;
  {
    std::lock_guard<std::mutex> lock(graph_mutex_);
    for (const auto& k : keyframes_) {
      if (k->finished && k->id != slot.id && k->id != slot.parent) {
        poses.push_back({k->id, k->kf.S_w_kf});
      }
    }
    S_w_slot = slot.kf.S_w_kf;
  }
  const std::vector<int> candidates =
      loop::SelectCandidates(poses, {slot.id, S_w_slot}, options_.loop.constraints.candidates,
                             options_.loop.min_loop_id_gap);
  for (const int id : candidates) AddConstraint(*Slot(id), slot, data, false, &loop_closed);
  stats_.times.constraints_s += watch.ElapsedSeconds();
  ++finished_since_optimisation_;
  if (loop_closed || finished_since_optimisation_ >= options_.loop.optimise_every_keyframes) {
    OptimiseGraph();
  }
}

void System::Finish() {
  RSSLAM_CHECK(!finished_);
  // The last frame's depth update, with the motion it was tracked with.
  if (held_job_) {
    std::unique_ptr<MappingJob> held = std::move(held_job_);
    held->delayed_raw = ImageF();
    DispatchJob(std::move(*held), nullptr);
  }
  finished_ = true;
  if (threaded()) {
    // End of stream: mapping drains its queue and closes the optimisation queue, which drains.
    mapping_queue_->Close();
    mapping_thread_.join();
    graph_thread_.join();
    if (worker_error_) std::rethrow_exception(worker_error_);
  }
  // The last keyframe's depth is final too: its constraints (a return to the start is found
  // here at the latest), then the final solve.
  if (current_ >= 0) {
    KeyframeSlot& last = *keyframes_[current_];
    FinishKeyframe(last, last.reference_dirty ? nullptr : last.reference);
  }
  OptimiseGraph();
}

std::optional<System::CarriedDepth> System::DepthInFirstKeyframe(double min_coverage) const {
  std::lock_guard<std::mutex> lock(graph_mutex_);
  if (keyframes_.empty() || current_ < 0 || stats_.reinitialisations > 0) return std::nullopt;
  const KeyframeSlot& first = *keyframes_.front();
  const auto CountValid = [](const DepthMap& d) {
    return static_cast<double>(std::count(d.valid.begin(), d.valid.end(), uint8_t{1}));
  };
  const double first_valid = std::max(1.0, CountValid(first.kf.depth));
  for (int i = current_; i > 0; --i) {
    const KeyframeSlot& from = *keyframes_[i];
    // S_first_from maps the keyframe's points (its units) into the first keyframe; in the
    // keyframe's units that is the rigid [R | t / s] PropagateDepth expects.
    const Sim3 S_first_from = first.kf.S_w_kf.Inverse() * from.kf.S_w_kf;
    const SE3 T_first_from(S_first_from.so3(), S_first_from.translation() / S_first_from.scale());
    Keyframe into;
    into.frame = first.kf.frame;
    depth::MakeKeyframeDepth(from.kf, T_first_from, options_.depth, &into);
    const double coverage = CountValid(into.depth) / first_valid;
    if (coverage >= min_coverage) return CarriedDepth{std::move(into.depth), from.id, coverage};
  }
  return CarriedDepth{first.kf.depth, first.id, 1.0};
}

void System::SetInitialDepth(DepthMap depth) {
  if (depth.width != options_.camera.width || depth.height != options_.camera.height ||
      depth.size() != static_cast<size_t>(depth.width) * depth.height) {
    throw InputError("", 0,
                     "initial depth: expected a " + std::to_string(options_.camera.width) + "x" +
                         std::to_string(options_.camera.height) + " depth map");
  }
  initial_depth_ = std::move(depth);
}

Trajectory System::KeyframeTrajectory() const {
  Trajectory out;
  for (const auto& slot : keyframes_) out.push_back({slot->t_s, slot->kf.S_w_kf.ToSE3()});
  return out;
}

std::vector<PlyPoint> System::PointCloud(float max_idepth_var, int min_validity) const {
  std::vector<PlyPoint> points;
  for (const auto& slot : keyframes_) {
    const DepthMap& d = slot->kf.depth;
    const ImageF& img = slot->kf.frame.image(0);
    const KeyframeRows rows(slot->kf.rows, options_.camera, options_.camera);
    for (int y = 0; y < d.height; ++y) {
      for (int x = 0; x < d.width; ++x) {
        const int i = d.index(x, y);
        if (!d.valid[i] || !(d.idepth[i] > 0) || d.idepth_var[i] > max_idepth_var ||
            d.validity[i] < min_validity) {
          continue;
        }
        // A raw keyframe's pixel from its row's camera (map/keyframe_rows.h, R2).
        const Vec3 p_kf =
            rows.moving() ? rows.BackProject(x, y, d.idepth[i])
                          : Vec3(options_.camera.Unproject({double(x), double(y)}) / d.idepth[i]);
        const Vec3 p_w = slot->kf.S_w_kf * p_kf;
        PlyPoint p;
        p.x = static_cast<float>(p_w.x());
        p.y = static_cast<float>(p_w.y());
        p.z = static_cast<float>(p_w.z());
        p.intensity = img(x, y);
        p.keyframe = slot->id;  // its pose's position in KeyframeTrajectory / keyframes.txt
        points.push_back(p);
      }
    }
  }
  return points;
}

}  // namespace rsslam::system

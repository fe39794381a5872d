#include "rsslam/system/keyframe_store.h"

#include "rsslam/util/error.h"

namespace rsslam::system {

const TrackingReference& KeyframeSlot::Reference(const PinholeCamera& camera,
                                                 const TrackingReference::Options& options) {
  if (reference_dirty || !reference) {
    reference = std::make_shared<const TrackingReference>(
        TrackingReference::Build(kf.frame.pyramid, kf.depth, camera, options, kf.rows));
    reference_dirty = false;
  }
  return *reference;
}

int KeyframeStore::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<int>(slots_.size());
}

KeyframeSlot* KeyframeStore::Slot(int id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return slots_.at(id).get();
}

Sim3 KeyframeStore::PoseOf(int id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return slots_.at(id)->kf.S_w_kf;
}

SE3 KeyframeStore::WorldPose(int id, const SE3& T_kf_f) const {
  return (PoseOf(id) * Sim3(T_kf_f)).ToSE3();
}

int KeyframeStore::Add(std::unique_ptr<KeyframeSlot> slot) {
  std::lock_guard<std::mutex> lock(mutex_);
  RSSLAM_CHECK(slot->id == static_cast<int>(slots_.size()));
  slots_.push_back(std::move(slot));
  return slots_.back()->id;
}

void KeyframeStore::Clear() {
  std::lock_guard<std::mutex> lock(mutex_);
  slots_.clear();
}

}  // namespace rsslam::system

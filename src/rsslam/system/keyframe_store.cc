#include "rsslam/system/keyframe_store.h"

#include "rsslam/util/error.h"

namespace rsslam::system {

const TrackingReference& KeyframeSlot::Reference(const PinholeCamera& camera,
                                                 const TrackingReference::Options& options) {
  if (reference_dirty || !reference) {
    const std::shared_ptr<const Keyframe> full = Full();
    reference = std::make_shared<const TrackingReference>(
        TrackingReference::Build(full->frame.pyramid, full->depth, camera, options, full->rows));
    reference_dirty = false;
  }
  return *reference;
}

std::shared_ptr<const Keyframe> KeyframeSlot::Full() const {
  if (!compact) return std::shared_ptr<const Keyframe>(std::shared_ptr<const Keyframe>(), &kf);
  auto full = std::make_shared<Keyframe>();
  full->frame.id = kf.frame.id;
  full->frame.timestamp_s = kf.frame.timestamp_s;
  full->frame.camera = kf.frame.camera;
  full->rows = kf.rows;
  compact->RestoreInto(full.get());
  return full;
}

void KeyframeSlot::Compact() {
  if (compact) return;
  compact = std::make_unique<const CompactKeyframe>(CompactKeyframe::From(kf));
  ImagePyramid().levels.swap(kf.frame.pyramid.levels);
  kf.frame.ReleaseGradients();
  DepthMap empty;
  empty.width = kf.depth.width;
  empty.height = kf.depth.height;
  std::swap(kf.depth, empty);
  reference.reset();
  reference_dirty = true;
}

void KeyframeSlot::Expand() {
  if (!compact) return;
  compact->RestoreInto(&kf);
  compact.reset();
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

void KeyframeStore::CompactOutside(int newest_id, int full_keyframes) {
  if (full_keyframes < 0) return;
  std::vector<KeyframeSlot*> old;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& slot : slots_) {
      if (slot->id + full_keyframes < newest_id && slot->retired && !slot->compact) {
        old.push_back(slot.get());
      }
    }
  }
  // Outside the lock: only the graph stage reads old keyframes' images and depth.
  for (KeyframeSlot* slot : old) slot->Compact();
}

size_t KeyframeStore::MemoryBytes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  size_t bytes = 0;
  for (const auto& slot : slots_) {
    bytes += slot->kf.MemoryBytes();
    if (slot->compact) bytes += slot->compact->MemoryBytes();
  }
  return bytes;
}

void KeyframeStore::Clear() {
  std::lock_guard<std::mutex> lock(mutex_);
  slots_.clear();
}

}  // namespace rsslam::system

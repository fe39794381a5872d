#include "rsslam/system/keyframe_store.h"

#include <algorithm>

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
  if (!is_compact()) return {std::shared_ptr<const Keyframe>(), &kf};  // not owned
  auto full = std::make_shared<Keyframe>();
  full->frame.id = kf.frame.id;
  full->frame.timestamp_s = kf.frame.timestamp_s;
  full->frame.camera = kf.frame.camera;
  full->rows = kf.rows;
  Compacted()->RestoreInto(full.get());
  return full;
}

std::shared_ptr<const CompactKeyframe> KeyframeSlot::Compacted() const {
  if (compact) return {std::shared_ptr<const CompactKeyframe>(), compact.get()};  // not owned
  RSSLAM_CHECK(spilled && spill_file != nullptr);
  return std::make_shared<const CompactKeyframe>(
      CompactKeyframe::Parse(spill_file->Read(*spilled)));
}

void KeyframeSlot::Compact() {
  if (is_compact()) return;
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
  if (!is_compact()) return;
  Compacted()->RestoreInto(&kf);
  compact.reset();
  if (spilled) spill_file->Release(*spilled);
  spilled.reset();
}

bool KeyframeSlot::Spill(SpillFile* file) {
  RSSLAM_CHECK(compact != nullptr);
  spilled = file->Append(compact->Serialize());
  if (!spilled) return false;
  spill_file = file;
  compact.reset();
  return true;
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

void KeyframeStore::CompactOutside(int newest_id, int full_keyframes, int compact_in_memory) {
  if (full_keyframes < 0) return;
  std::vector<KeyframeSlot*> outside;  // of the active map, in id order
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& slot : slots_) {
      if (slot->id + full_keyframes < newest_id) outside.push_back(slot.get());
    }
  }
  // Outside the lock: only the graph stage reads old keyframes' images and depth.
  for (KeyframeSlot* slot : outside) {
    if (slot->retired) slot->Compact();
  }
  if (compact_in_memory < 0) return;
  outside.erase(std::remove_if(outside.begin(), outside.end(),
                               [](const KeyframeSlot* slot) { return !slot->compact; }),
                outside.end());
  const int excess = static_cast<int>(outside.size()) - compact_in_memory;
  for (int i = 0; i < excess; ++i) {
    if (!outside[i]->Spill(&spill_)) {
      std::lock_guard<std::mutex> lock(mutex_);
      spill_error_ = spill_.error();
      return;  // the rest stays in memory: the run goes on
    }
  }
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

KeyframeStore::SpillStats KeyframeStore::Spilled() const {
  std::lock_guard<std::mutex> lock(mutex_);
  SpillStats s;
  for (const auto& slot : slots_) s.keyframes += slot->spilled.has_value();
  s.bytes = spill_.live_bytes();
  s.error = spill_error_;
  return s;
}

void KeyframeStore::Clear() {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& slot : slots_) {
    if (slot->spilled) spill_.Release(*slot->spilled);
  }
  slots_.clear();
}

}  // namespace rsslam::system

// The keyframe store's memory policy: compact outside the active map, the oldest compact ones on
// disk, each read back as it was.
#include "rsslam/system/keyframe_store.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include "rsslam/testing/keyframe_slot.h"

namespace rsslam::system {
namespace {

namespace fs = std::filesystem;

using testing::RetiredSlot;

bool SameImage(const ImageF& a, const ImageF& b) {
  if (a.width() != b.width() || a.height() != b.height()) return false;
  for (int y = 0; y < a.height(); ++y) {
    if (std::memcmp(a.row(y), b.row(y), a.width() * sizeof(float)) != 0) return false;
  }
  return true;
}

fs::path EmptyDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("rsslam_store_test_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(KeyframeStore, TheOldestCompactKeyframesGoToDiskAndComeBackAsTheyWere) {
  KeyframeStore store(EmptyDir("spill").string());
  std::vector<std::unique_ptr<KeyframeSlot>> originals;
  for (int id = 0; id < 10; ++id) {
    originals.push_back(RetiredSlot(id));
    store.Add(RetiredSlot(id));
  }
  // Newest 9: ids 0..6 are outside the two newest full ones; of those the three newest (4..6)
  // stay compact in memory, 0..3 go to disk.
  store.CompactOutside(9, 2, 3);
  for (int id = 0; id < 10; ++id) {
    const KeyframeSlot& s = *store.Slot(id);
    EXPECT_EQ(s.is_compact(), id <= 6) << id;
    EXPECT_EQ(s.spilled.has_value(), id <= 3) << id;
  }
  const KeyframeStore::SpillStats spilled = store.Spilled();
  EXPECT_EQ(spilled.keyframes, 4);
  EXPECT_GT(spilled.bytes, 4 * 40 * 30u);
  EXPECT_EQ(spilled.error, "");
  for (const int id : {0, 3, 5, 8}) {
    const std::shared_ptr<const Keyframe> full = store.Slot(id)->Full();
    EXPECT_EQ(full->depth.idepth, originals[id]->kf.depth.idepth) << id;
    EXPECT_EQ(full->depth.valid, originals[id]->kf.depth.valid) << id;
    EXPECT_TRUE(SameImage(full->frame.image(1), originals[id]->kf.frame.image(1))) << id;
  }
  // A relocalisation onto one brings it back whole and frees its disk space.
  store.Slot(2)->Expand();
  EXPECT_FALSE(store.Slot(2)->is_compact());
  EXPECT_EQ(store.Slot(2)->kf.depth.idepth, originals[2]->kf.depth.idepth);
  EXPECT_EQ(store.Spilled().keyframes, 3);
  EXPECT_LT(store.Spilled().bytes, spilled.bytes);
}

TEST(KeyframeStore, WithoutADiskTheCompactKeyframesStayInMemoryAndTheReasonIsKept) {
  const fs::path missing = EmptyDir("nodisk") / "gone";
  KeyframeStore store(missing.string());
  for (int id = 0; id < 6; ++id) store.Add(RetiredSlot(id));
  store.CompactOutside(5, 2, 0);
  for (int id = 0; id <= 2; ++id) {
    EXPECT_TRUE(store.Slot(id)->compact != nullptr) << id;
    EXPECT_FALSE(store.Slot(id)->spilled.has_value()) << id;
  }
  EXPECT_EQ(store.Spilled().keyframes, 0);
  EXPECT_NE(store.Spilled().error.find(missing.string()), std::string::npos);
  EXPECT_EQ(store.Slot(1)->Full()->depth.idepth[1], 0.5f + 0.01f);
}

TEST(KeyframeStore, MinusOneKeepsEveryCompactKeyframeInMemory) {
  KeyframeStore store(EmptyDir("never").string());
  for (int id = 0; id < 8; ++id) store.Add(RetiredSlot(id));
  store.CompactOutside(7, 2, -1);
  EXPECT_EQ(store.Spilled().keyframes, 0);
  EXPECT_TRUE(store.Slot(0)->compact != nullptr);
}

}  // namespace
}  // namespace rsslam::system

#include "rsslam/util/key_index.h"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>
#include <unordered_map>

namespace rsslam {
namespace {

TEST(KeyIndex, NumbersKeysInFirstSeenOrderAcrossGrowthAsAMapWould) {
  KeyIndex index;  // starts at its smallest table, so it grows many times below
  std::unordered_map<uint64_t, uint32_t> reference;
  std::mt19937_64 rng(7);
  // Keys from a small range (many repeats) and voxel-like keys differing in low bits of each
  // 21-bit field.
  for (int i = 0; i < 200000; ++i) {
    const uint64_t key = i % 3 == 0 ? rng() % 5000
                                    : (rng() % 64) | (rng() % 64) << 21 | (rng() % 64) << 42;
    bool added = false;
    const uint32_t n = index.Find(key, &added);
    const auto [it, inserted] = reference.emplace(key, static_cast<uint32_t>(reference.size()));
    ASSERT_EQ(added, inserted) << "key " << key;
    ASSERT_EQ(n, it->second) << "key " << key;
  }
  EXPECT_EQ(index.size(), reference.size());
  EXPECT_GT(index.size(), 100000u);
  // At most half full: slots of 12 bytes for at most 2 × 2 × the keys.
  EXPECT_LE(index.MemoryBytes(), 4 * 12 * index.size());
}

TEST(KeyIndex, ZeroAndLargeKeysAreKeysAndTheReservedOneIsRefused) {
  KeyIndex index(4);
  bool added = false;
  EXPECT_EQ(index.Find(0, &added), 0u);
  EXPECT_TRUE(added);
  EXPECT_EQ(index.Find(KeyIndex::kFreeKey - 1, &added), 1u);
  EXPECT_TRUE(added);
  EXPECT_EQ(index.Find(0, &added), 0u);
  EXPECT_FALSE(added);
  EXPECT_THROW(index.Find(KeyIndex::kFreeKey, &added), std::invalid_argument);
  EXPECT_EQ(index.size(), 2u);
}

}  // namespace
}  // namespace rsslam

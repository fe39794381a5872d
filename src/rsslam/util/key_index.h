// Numbers 64-bit keys 0, 1, 2, ... in the order they are first seen: an open-addressing table of
// the keys (linear probing, at most half full), 12 bytes a slot and no allocation per key, where
// a node-based map costs a heap node per key (the sparse cloud's voxels: hundreds of thousands).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace rsslam {

class KeyIndex {
 public:
  // The all-ones key marks a free slot, so it cannot be numbered.
  static constexpr uint64_t kFreeKey = ~uint64_t{0};

  explicit KeyIndex(size_t expected_keys = 0);
  // The key's number; `*added` says whether it was seen here first. `key` != kFreeKey.
  uint32_t Find(uint64_t key, bool* added);
  size_t size() const { return size_; }
  size_t MemoryBytes() const;

 private:
  size_t SlotOf(uint64_t key) const;  // the key's slot, or the free one where it would go
  void Grow();                        // doubles the slots and re-inserts every key

  std::vector<uint64_t> keys_;    // kFreeKey where free; size a power of two
  std::vector<uint32_t> number_;  // of the key in the same slot
  size_t size_ = 0;
  int shift_ = 64;  // 64 − log2(slots): the hash's top bits pick the slot
};

}  // namespace rsslam

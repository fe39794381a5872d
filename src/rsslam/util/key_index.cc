#include "rsslam/util/key_index.h"

#include <stdexcept>
#include <utility>

namespace rsslam {
namespace {

constexpr size_t kMinSlots = 16;

// Fibonacci hashing: the product's top bits mix every bit of the key (voxel keys differ mostly
// in their low bits of each axis).
constexpr uint64_t kGoldenRatio64 = 0x9E3779B97F4A7C15ull;

}  // namespace

KeyIndex::KeyIndex(size_t expected_keys) {
  size_t slots = kMinSlots;
  while (slots < 2 * expected_keys) slots *= 2;
  keys_.assign(slots, kFreeKey);
  number_.assign(slots, 0);
  shift_ = 64;
  for (size_t s = slots; s > 1; s /= 2) --shift_;
}

size_t KeyIndex::SlotOf(uint64_t key) const {
  const size_t mask = keys_.size() - 1;
  size_t slot = static_cast<size_t>((key * kGoldenRatio64) >> shift_);
  while (keys_[slot] != key && keys_[slot] != kFreeKey) slot = (slot + 1) & mask;
  return slot;
}

uint32_t KeyIndex::Find(uint64_t key, bool* added) {
  if (key == kFreeKey) throw std::invalid_argument("KeyIndex: the all-ones key is reserved");
  size_t slot = SlotOf(key);
  *added = keys_[slot] == kFreeKey;
  if (!*added) return number_[slot];
  if (2 * (size_ + 1) > keys_.size()) {
    Grow();
    slot = SlotOf(key);
  }
  keys_[slot] = key;
  number_[slot] = static_cast<uint32_t>(size_);
  return static_cast<uint32_t>(size_++);
}

void KeyIndex::Grow() {
  const std::vector<uint64_t> old_keys =
      std::exchange(keys_, std::vector<uint64_t>(2 * keys_.size(), kFreeKey));
  const std::vector<uint32_t> old_number =
      std::exchange(number_, std::vector<uint32_t>(2 * number_.size(), 0));
  --shift_;
  for (size_t i = 0; i < old_keys.size(); ++i) {
    if (old_keys[i] == kFreeKey) continue;
    const size_t slot = SlotOf(old_keys[i]);
    keys_[slot] = old_keys[i];
    number_[slot] = old_number[i];
  }
}

size_t KeyIndex::MemoryBytes() const {
  return keys_.capacity() * sizeof(uint64_t) + number_.capacity() * sizeof(uint32_t);
}

}  // namespace rsslam

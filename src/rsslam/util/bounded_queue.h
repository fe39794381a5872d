// A bounded multi-producer / multi-consumer queue with an explicit end of stream, joining the
// threaded runner's stages (system/). Push blocks while full; Pop blocks while empty and returns
// nullopt once the queue is closed and drained. No polling, no sleeps.
#pragma once

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>

#include "rsslam/util/error.h"

namespace rsslam {

template <typename T>
class BoundedQueue {
 public:
  explicit BoundedQueue(size_t capacity) : capacity_(capacity) { RSSLAM_CHECK(capacity > 0); }

  // Returns false (and drops the item) if the queue was closed.
  bool Push(T item) {
    std::unique_lock<std::mutex> lock(mutex_);
    not_full_.wait(lock, [&] { return closed_ || items_.size() < capacity_; });
    if (closed_) return false;
    items_.push_back(std::move(item));
    not_empty_.notify_one();
    return true;
  }

  // Non-blocking push; false if full or closed.
  bool TryPush(T item) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (closed_ || items_.size() >= capacity_) return false;
    items_.push_back(std::move(item));
    not_empty_.notify_one();
    return true;
  }

  // Push that makes room instead of waiting: when full, the oldest queued item for which
  // `evictable(item)` holds is removed (and counted in *evicted); it waits only while the queue
  // is full of items that may not be evicted. False if the queue was closed.
  template <typename Pred>
  bool PushEvicting(T item, Pred evictable, int* evicted) {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      if (closed_) return false;
      if (items_.size() < capacity_) break;
      auto it = std::find_if(items_.begin(), items_.end(), evictable);
      if (it != items_.end()) {
        items_.erase(it);
        if (evicted) ++*evicted;
        break;
      }
      not_full_.wait(lock);
    }
    items_.push_back(std::move(item));
    not_empty_.notify_one();
    return true;
  }

  std::optional<T> Pop() {
    std::unique_lock<std::mutex> lock(mutex_);
    not_empty_.wait(lock, [&] { return closed_ || !items_.empty(); });
    if (items_.empty()) return std::nullopt;  // closed and drained
    T item = std::move(items_.front());
    items_.pop_front();
    not_full_.notify_one();
    return item;
  }

  // End of stream: consumers drain what is queued, then Pop returns nullopt.
  void Close() {
    std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
    not_empty_.notify_all();
    not_full_.notify_all();
  }

  size_t size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return items_.size();
  }

 private:
  const size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable not_empty_, not_full_;
  std::deque<T> items_;
  bool closed_ = false;
};

}  // namespace rsslam

// Splits rows [0, height) into contiguous bands, one per thread. Callers only pass functions whose
// rows are independent (each row writes only its own pixels), so the result is the same for any
// thread count: the split changes scheduling, never arithmetic.
#pragma once

#include <algorithm>
#include <functional>
#include <thread>
#include <vector>

namespace rsslam::depth {

inline void ParallelRows(int height, int num_threads,
                         const std::function<void(int thread, int y_begin, int y_end)>& fn) {
  const int n = std::max(1, std::min(num_threads, height));
  if (n == 1) {
    fn(0, 0, height);
    return;
  }
  std::vector<std::thread> threads;
  threads.reserve(n - 1);
  for (int t = 1; t < n; ++t) {
    threads.emplace_back(fn, t, height * t / n, height * (t + 1) / n);
  }
  fn(0, 0, height / n);
  for (std::thread& th : threads) th.join();
}

}  // namespace rsslam::depth

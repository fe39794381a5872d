// Splits rows [0, height) over threads in interleaved bands of kBandRows rows (thread t takes bands
// t, t + n, t + 2n, ...), so that texture-rich and empty parts of an image are shared evenly
// (two contiguous halves leave one thread waiting on the other's textured half).
// Callers only pass functions whose rows are independent (each row writes only its own pixels) and
// that accumulate per thread, so the result is the same for any thread count: the split changes
// scheduling, never arithmetic.
#pragma once

#include <algorithm>
#include <functional>
#include <thread>
#include <vector>

namespace rsslam {

// fn(thread, y_begin, y_end) is called once per band, bands of one thread in increasing order.
inline void ParallelRows(int height, int num_threads,
                         const std::function<void(int thread, int y_begin, int y_end)>& fn) {
  constexpr int kBandRows = 16;
  const int num_bands = (height + kBandRows - 1) / kBandRows;
  const int n = std::max(1, std::min(num_threads, num_bands));
  if (n == 1) {
    fn(0, 0, height);
    return;
  }
  auto run = [&](int t) {
    for (int b = t; b < num_bands; b += n) {
      fn(t, b * kBandRows, std::min(height, (b + 1) * kBandRows));
    }
  };
  std::vector<std::thread> threads;
  threads.reserve(n - 1);
  for (int t = 1; t < n; ++t) threads.emplace_back(run, t);
  run(0);
  for (std::thread& th : threads) th.join();
}

}  // namespace rsslam

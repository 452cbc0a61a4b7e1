// Deterministic parallel loops with an explicit thread count.
#pragma once

#include <algorithm>
#include <thread>
#include <vector>

namespace rigcal {

/// Number of fixed ranges a reduction is split into, whatever the thread count: each range is
/// summed in order and the ranges are summed in range order, so results are bit-identical for
/// any num_threads.
inline constexpr int kReductionParts = 16;

/// Calls fn(part, begin, end) for `parts` contiguous ranges of [0, n), part p covering
/// [n p / parts, n (p+1) / parts). The parts are spread over `num_threads` threads
/// (thread t runs parts t, t + T, ...). fn must only write to per-part state.
template <class Fn>
void parallelRanges(int n, int parts, int num_threads, Fn&& fn) {
  parts = std::max(1, parts);
  const auto range = [&](int p, int* b, int* e) {
    *b = static_cast<int>(static_cast<long long>(n) * p / parts);
    *e = static_cast<int>(static_cast<long long>(n) * (p + 1) / parts);
  };
  const int T = std::max(1, std::min(num_threads, parts));
  const auto worker = [&](int t) {
    for (int p = t; p < parts; p += T) {
      int b, e;
      range(p, &b, &e);
      fn(p, b, e);
    }
  };
  if (T == 1) {
    worker(0);
    return;
  }
  std::vector<std::thread> threads;
  threads.reserve(T - 1);
  for (int t = 1; t < T; ++t) threads.emplace_back(worker, t);
  worker(0);
  for (auto& th : threads) th.join();
}

}  // namespace rigcal

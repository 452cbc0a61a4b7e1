// Deterministic static partition of [0, n) over an explicit number of threads.
#pragma once

#include <algorithm>
#include <thread>
#include <vector>

namespace rigcal {

/// Calls fn(part, begin, end) for `parts` contiguous ranges of [0, n), part p covering
/// [n p / parts, n (p+1) / parts), each on its own thread when parts > 1. Callers reduce the
/// per-part results in part order, so a fixed `parts` gives bit-identical results.
template <class Fn>
void parallelRanges(int n, int parts, Fn&& fn) {
  parts = std::max(1, std::min(parts, std::max(n, 1)));
  if (parts == 1) {
    fn(0, 0, n);
    return;
  }
  std::vector<std::thread> threads;
  threads.reserve(parts - 1);
  for (int p = 1; p < parts; ++p) {
    const int b = static_cast<int>(static_cast<long long>(n) * p / parts);
    const int e = static_cast<int>(static_cast<long long>(n) * (p + 1) / parts);
    threads.emplace_back([&fn, p, b, e] { fn(p, b, e); });
  }
  fn(0, 0, static_cast<int>(static_cast<long long>(n) / parts));
  for (auto& t : threads) t.join();
}

}  // namespace rigcal

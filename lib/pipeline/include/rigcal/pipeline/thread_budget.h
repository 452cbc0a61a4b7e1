// The threads one parallel step of the initial guess may use. Lidars estimated side by side each
// hold a fixed share of the run's threads, and a ThreadPool holds the rest: a lidar whose
// estimate is done returns its share there, and the parallel steps of the lidars still running
// borrow from it for as long as the step lasts. The steps fill fixed result slots, so how many
// threads a step got changes no result.
#pragma once

#include <algorithm>
#include <atomic>

namespace rigcal {

class ThreadPool {
 public:
  explicit ThreadPool(int spare) : spare_(std::max(0, spare)) {}
  /// Up to `want` spare threads (0 when none are free); give them back with give().
  int take(int want) {
    int have = spare_.load(), got = 0;
    do {
      got = std::max(0, std::min(want, have));
    } while (got > 0 && !spare_.compare_exchange_weak(have, have - got));
    return got;
  }
  void give(int n) { spare_ += std::max(0, n); }

 private:
  std::atomic<int> spare_;
};

/// `own` threads, plus whatever `pool` (when given) has spare when a step starts. An int converts
/// to a fixed budget of that many threads.
struct ThreadBudget {
  ThreadBudget(int threads = 1) : own(std::max(1, threads)) {}
  ThreadBudget(int threads, ThreadPool* spare) : own(std::max(1, threads)), pool(spare) {}
  int own;
  ThreadPool* pool = nullptr;
};

}  // namespace rigcal

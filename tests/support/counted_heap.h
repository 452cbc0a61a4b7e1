// Counts every operator new of the test binary that includes this header: the bytes live now and
// the peak since resetPeak(). It replaces the global allocation functions, so include it from
// exactly one source file of a binary (each test binary here is one file).
#pragma once

#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <new>

namespace rigcal::test {

inline std::atomic<std::int64_t> g_live{0}, g_peak{0};
inline constexpr std::size_t kHeapHeader = alignof(std::max_align_t);

inline void* countedAlloc(std::size_t n) {
  void* p = std::malloc(n + kHeapHeader);
  if (!p) throw std::bad_alloc();
  *static_cast<std::size_t*>(p) = n;
  const std::int64_t now = g_live.fetch_add(static_cast<std::int64_t>(n)) + static_cast<std::int64_t>(n);
  std::int64_t peak = g_peak.load();
  while (now > peak && !g_peak.compare_exchange_weak(peak, now)) {
  }
  return static_cast<char*>(p) + kHeapHeader;
}
inline void countedFree(void* q) {
  if (!q) return;
  void* p = static_cast<char*>(q) - kHeapHeader;
  g_live.fetch_sub(static_cast<std::int64_t>(*static_cast<std::size_t*>(p)));
  std::free(p);
}
/// Starts a new peak at the bytes live now.
inline void resetPeak() { g_peak.store(g_live.load()); }

}  // namespace rigcal::test

void* operator new(std::size_t n) { return rigcal::test::countedAlloc(n); }
void* operator new[](std::size_t n) { return rigcal::test::countedAlloc(n); }
void operator delete(void* p) noexcept { rigcal::test::countedFree(p); }
void operator delete[](void* p) noexcept { rigcal::test::countedFree(p); }
void operator delete(void* p, std::size_t) noexcept { rigcal::test::countedFree(p); }
void operator delete[](void* p, std::size_t) noexcept { rigcal::test::countedFree(p); }

// Process CPU and wall clocks and the peak resident memory, for the bench suites (internal).
#pragma once

#include <time.h>

#include <chrono>
#include <fstream>
#include <string>

#include "rigcal/bench/suites.h"

namespace rigcal::bench::measure {

inline double processCpu() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

inline double wallNow() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

class Stopwatch {
 public:
  Stopwatch() : cpu0_(processCpu()), wall0_(wallNow()) {}
  Timing elapsed() const { return Timing{processCpu() - cpu0_, wallNow() - wall0_}; }

 private:
  double cpu0_, wall0_;
};

template <typename F>
Timing timed(F&& f) {
  const Stopwatch w;
  f();
  return w.elapsed();
}

/// A line "<key>: N kB" of /proc/self/status (VmRSS, VmHWM) [bytes]; -1 when absent.
inline double procStatusBytes(const std::string& key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key + ":", 0) == 0) return 1024.0 * std::stod(line.substr(key.size() + 1));
  return -1.0;
}

/// Resets the process's peak resident set size (VmHWM) to its current one (Linux >= 4.0, proc(5)
/// clear_refs "5"); false when the kernel refuses.
inline bool resetPeakRss() {
  std::ofstream f("/proc/self/clear_refs");
  f << "5";
  f.flush();
  return static_cast<bool>(f);
}

}  // namespace rigcal::bench::measure

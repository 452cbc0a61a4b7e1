// Streaming stop detection (pipeline/stop_detection.h streamStops over a core/scan_source.h
// ScanSource): on a small simulated continuous stop-and-go recording it integrates exactly what
// detectStops + integrateStops give on the whole capture, bit for bit, also when the source hands
// the scans out of stamp order; and it never holds a lidar's whole recording: the heap it keeps at
// its peak is bounded by its result plus a few scans, measured by counting every allocation of
// this test binary (the whole-capture path, measured the same way, exceeds that bound).
#include <gtest/gtest.h>

#include <algorithm>

#include "rigcal/pipeline/stop_detection.h"
#include "rigcal/sim/simulator.h"
#include "support/counted_heap.h"
#include "support/recorded_sweep.h"


using namespace rigcal;
using rigcal::test::g_live;
using rigcal::test::g_peak;
using rigcal::test::resetPeak;
using rigcal::test::recordedSweep;

namespace {

const Capture& recorded() {
  static const Capture c = rigcal::test::captureOf(sim::simulate(recordedSweep(4, 12.0)), false);
  return c;
}

// The recording with base poses: still on the first and last thirds, a 5 deg turn between.
Capture withPoses(Capture c) {
  const std::int64_t t0 = c.lidars[0].scans.front().stamp_ns, t1 = c.lidars[0].scans.back().stamp_ns;
  for (std::int64_t t = t0 - 100'000'000; t <= t1 + 200'000'000; t += 10'000'000) {
    const double u = std::clamp(3.0 * double(t - t0) / double(t1 - t0) - 1.0, 0.0, 1.0);
    c.base_poses.push_back({t, makeSE3(expSO3(Vec3(0, 0, u * 5.0 * M_PI / 180.0)), Vec3::Zero())});
  }
  c.base_poses_source = "test poses";
  return c;
}

// A source over an in-memory capture. It hands out a fresh copy of each scan (as a reader decodes
// one), in log-time order across lidars; with `swap_pairs` each lidar's consecutive scans come in
// swapped pairs (out of stamp order). It counts how many scans each pass handed out.
class CaptureSource final : public ScanSource {
 public:
  CaptureSource(const Capture& capture, bool swap_pairs) : capture_(capture) {
    skeleton_ = capture;
    for (auto& l : skeleton_.lidars) l.scans.clear();
    for (std::size_t k = 0; k < capture.lidars.size(); ++k)
      for (std::size_t i = 0; i < capture.lidars[k].scans.size(); ++i) order_.push_back({k, i});
    std::stable_sort(order_.begin(), order_.end(), [&](const auto& a, const auto& b) {
      return capture.lidars[a.first].scans[a.second].stamp_ns < capture.lidars[b.first].scans[b.second].stamp_ns;
    });
    if (swap_pairs)
      for (std::size_t k = 0; k < capture.lidars.size(); ++k) {
        std::vector<std::size_t> at;  // positions of lidar k's scans in order_
        for (std::size_t p = 0; p < order_.size(); ++p)
          if (order_[p].first == k) at.push_back(p);
        for (std::size_t i = 0; i + 1 < at.size(); i += 2) std::swap(order_[at[i]].second, order_[at[i + 1]].second);
      }
  }
  const Capture& skeleton() const override { return skeleton_; }
  std::vector<ScanCounts> forEachScan(const std::vector<bool>& wanted, const Sink& sink) override {
    std::vector<ScanCounts> counts(capture_.lidars.size());
    ++passes;
    for (const auto& [k, i] : order_) {
      if (!wanted.at(k)) continue;
      Scan copy = capture_.lidars[k].scans[i];
      counts[k].points += static_cast<std::int64_t>(copy.size());
      ++counts[k].scans;
      sink(k, std::move(copy));
    }
    return counts;
  }
  int passes = 0;

 private:
  const Capture& capture_;
  Capture skeleton_;
  std::vector<std::pair<std::size_t, std::size_t>> order_;
};

std::int64_t heapBytes(const Scan& s) {
  return static_cast<std::int64_t>(s.intensity.capacity() * sizeof(float) + s.time_s.capacity() * sizeof(float) +
                                   s.label.capacity() * sizeof(std::int32_t));
}

void expectSame(const Capture& a, const Capture& b) {
  ASSERT_EQ(a.lidars.size(), b.lidars.size());
  for (std::size_t k = 0; k < a.lidars.size(); ++k) {
    const LidarRecording &x = a.lidars[k], &y = b.lidars[k];
    EXPECT_EQ(x.points, y.points) << x.name;
    EXPECT_EQ(x.dropped, y.dropped) << x.name;
    EXPECT_EQ(x.files, y.files) << x.name;
    ASSERT_EQ(x.scans.size(), y.scans.size()) << x.name;
    for (std::size_t j = 0; j < x.scans.size(); ++j) {
      EXPECT_EQ(x.scans[j].stamp_ns, y.scans[j].stamp_ns) << x.name << " " << j;
      ASSERT_EQ(x.scans[j].points.cols(), y.scans[j].points.cols()) << x.name << " " << j;
      EXPECT_TRUE(x.scans[j].points == y.scans[j].points) << x.name << " " << j;
      EXPECT_EQ(x.scans[j].intensity, y.scans[j].intensity) << x.name << " " << j;
      EXPECT_EQ(x.scans[j].label, y.scans[j].label) << x.name << " " << j;
      EXPECT_EQ(x.scans[j].time_s, y.scans[j].time_s) << x.name << " " << j;
    }
  }
}

void expectSameStops(const StopDetection& a, const StopDetection& b) {
  EXPECT_EQ(a.motion, b.motion);
  EXPECT_EQ(a.step_rotation_deg, b.step_rotation_deg);
  EXPECT_EQ(a.step_translation_m, b.step_translation_m);
  ASSERT_EQ(a.stops.size(), b.stops.size());
  for (std::size_t j = 0; j < a.stops.size(); ++j) {
    EXPECT_EQ(a.stops[j].first_scan, b.stops[j].first_scan);
    EXPECT_EQ(a.stops[j].last_scan, b.stops[j].last_scan);
    EXPECT_EQ(a.stops[j].from_ns, b.stops[j].from_ns);
    EXPECT_EQ(a.stops[j].to_ns, b.stops[j].to_ns);
    EXPECT_EQ(a.stops[j].stamp_ns, b.stops[j].stamp_ns);
    EXPECT_EQ(a.stops[j].scans, b.stops[j].scans);
  }
}

}  // namespace

// Motion from the base lidar (scan-to-scan ICP of the downsampled base scans), the scans handed
// out of stamp order.
TEST(StreamStops, FromTheBaseLidarIntegratesBitForBitLikeTheWholeCapture) {
  const Capture& whole = recorded();
  ASSERT_EQ(whole.lidars.size(), 2u);
  ASSERT_GT(whole.lidars[0].scans.size(), 30u);
  StopDetectionSettings sd;
  sd.enabled = true;
  StopDetection want_d = detectStops(whole, sd, 2);
  ASSERT_EQ(want_d.motion, "lidar");
  ASSERT_EQ(want_d.stops.size(), 4u);
  const Capture want = integrateStops(whole, &want_d, sd);
  CaptureSource source(whole, true);
  StopDetection got_d;
  const Capture got = streamStops(source, sd, 2, &got_d);
  EXPECT_EQ(source.passes, 2);
  EXPECT_TRUE(got.stops_integrated);
  expectSameStops(got_d, want_d);
  expectSame(got, want);
}

// Motion from given poses; one scan, every still scan or two per stop; scans in or out of stamp
// order.
TEST(StreamStops, FromPosesIntegratesBitForBitLikeTheWholeCapture) {
  const Capture whole = withPoses(recorded());
  for (const int max_scans : {1, 0, 2}) {
    for (const bool swap : {false, true}) {
      SCOPED_TRACE("max_scans " + std::to_string(max_scans) + (swap ? ", out of stamp order" : ""));
      StopDetectionSettings sd;
      sd.enabled = true;
      sd.max_scans = max_scans;
      StopDetection want_d = detectStops(whole, sd);
      ASSERT_EQ(want_d.motion, "poses");
      ASSERT_EQ(want_d.stops.size(), 2u);
      const Capture want = integrateStops(whole, &want_d, sd);
      CaptureSource source(whole, swap);
      StopDetection got_d;
      const Capture got = streamStops(source, sd, 1, &got_d);
      EXPECT_EQ(source.passes, 2);
      expectSameStops(got_d, want_d);
      expectSame(got, want);
      if (max_scans == 0) {
        EXPECT_GT(got_d.stops[0].scans[0], 2);  // several scans concatenated
      }
    }
  }
}

// Motion from poses, so that the peak is what is kept of the scans (the lidar motion adds the
// downsampled base scans and their registration, which do not depend on how the scans are read).
TEST(StreamStops, HoldsItsResultAndAFewScansNeverALidarsRecording) {
  const Capture whole = withPoses(recorded());
  StopDetectionSettings sd;
  sd.enabled = true;  // max_scans 1: one scan per lidar and stop
  std::int64_t max_scan = 0, all_scans = 0;
  for (const auto& l : whole.lidars)
    for (const Scan& s : l.scans) max_scan = std::max(max_scan, heapBytes(s)), all_scans += heapBytes(s);
  ASSERT_GT(max_scan, 10'000);

  CaptureSource source(whole, false);
  StopDetection d;
  const std::int64_t before = g_live.load();
  resetPeak();
  const Capture got = streamStops(source, sd, 2, &d);
  const std::int64_t streamed_peak = g_peak.load() - before;
  std::int64_t result = 0;
  for (const auto& l : got.lidars)
    for (const Scan& s : l.scans) result += heapBytes(s);
  // Bookkeeping per scan read (stamps, extents) is a few dozen bytes; the scan in flight and the
  // copy the source hands out are at most two scans.
  std::int64_t n_scans = 0;
  for (const auto& l : whole.lidars) n_scans += static_cast<std::int64_t>(l.scans.size());
  const std::int64_t bound = result + 3 * max_scan + 256 * n_scans;
  std::printf("streamed peak %lld B: result %lld B + %.2f scans (largest scan %lld B; all scans %lld B)\n",
              static_cast<long long>(streamed_peak), static_cast<long long>(result),
              double(streamed_peak - result) / double(max_scan), static_cast<long long>(max_scan),
              static_cast<long long>(all_scans));
  EXPECT_LE(streamed_peak, bound);

  // The whole-capture path, measured the same way, holds every scan: above the bound, so the
  // measurement sees a buffered recording.
  const std::int64_t before_whole = g_live.load();
  resetPeak();
  {
    Capture c = whole;
    StopDetection wd = detectStops(c, sd, 2);
    c = integrateStops(std::move(c), &wd, sd);
  }
  const std::int64_t whole_peak = g_peak.load() - before_whole;
  std::printf("whole-capture peak %lld B\n", static_cast<long long>(whole_peak));
  EXPECT_GT(whole_peak, bound);
}

// Stop detection (pipeline/stop_detection.h): the run rule on hand-made step patterns, detection
// from given poses on a stop-and-go profile whose still windows are known, detection from the base
// lidar on a small simulated continuous stop-and-go recording (simulator: record_between_stops),
// and the integration of each lidar's scans over every stop. Every check compares against the
// simulated truth, so a missed, merged or split stop, or a stop window that reaches into the motion,
// fails.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "rigcal/core/error.h"
#include "rigcal/pipeline/stop_detection.h"
#include "rigcal/sim/simulator.h"
#include "support/recorded_sweep.h"

using namespace rigcal;
using rigcal::test::captureOf;
using rigcal::test::recordedSweep;

namespace {

constexpr std::int64_t kMs = 1'000'000;

std::vector<bool> steps(const std::string& pattern) {  // '.' still, 'x' moving
  std::vector<bool> s;
  for (char c : pattern) s.push_back(c == '.');
  return s;
}

// Every true still window holds exactly one detected stop and every detected stop lies inside a
// true window: a missed stop, two stops merged across a motion or one stop split in two fail.
void expectOneStopPerWindow(const std::vector<DetectedStop>& found,
                            const std::vector<std::pair<std::int64_t, std::int64_t>>& truth) {
  ASSERT_EQ(found.size(), truth.size());
  for (std::size_t j = 0; j < truth.size(); ++j) {
    EXPECT_GE(found[j].from_ns, truth[j].first) << "stop " << j;
    EXPECT_LE(found[j].to_ns, truth[j].second) << "stop " << j;
    EXPECT_GE(found[j].stamp_ns, found[j].from_ns) << "stop " << j;
    EXPECT_LT(found[j].stamp_ns, found[j].to_ns) << "stop " << j;
  }
}

}  // namespace

TEST(StopRuns, ScansStillWithBothNeighboursFormAStop) {
  // 14 scans, 13 steps: moving steps 4, 9 and 10.
  const std::vector<bool> pattern = steps("....x....xx..");
  const auto runs = stopRuns(pattern, 14, 2);
  // Scans 4 and 5 touch step 4, scans 9..11 steps 9 and 10: they leave their stops. Scan 13 ends
  // the recording (no step after it) and joins scan 12.
  ASSERT_EQ(runs.size(), 3u);
  EXPECT_EQ(runs[0], std::make_pair(std::size_t(0), std::size_t(3)));
  EXPECT_EQ(runs[1], std::make_pair(std::size_t(6), std::size_t(8)));
  EXPECT_EQ(runs[2], std::make_pair(std::size_t(12), std::size_t(13)));
  // min_scans drops short runs; a single moving step splits a stop in two.
  EXPECT_EQ(stopRuns(pattern, 14, 3).size(), 2u);
  EXPECT_EQ(stopRuns(pattern, 14, 4).size(), 1u);
  EXPECT_EQ(stopRuns(steps("......x......"), 14, 3).size(), 2u);
  EXPECT_EQ(stopRuns(steps("xxxx"), 5, 1).size(), 0u);
  EXPECT_EQ(stopRuns(steps("...."), 5, 1).size(), 1u);
  EXPECT_EQ(stopRuns({}, 1, 1).size(), 1u);  // one scan: still
}

TEST(StopDetection, FromPosesFindsEveryStopOfAStopAndGoProfile) {
  // Base scans every 100 ms; the base turns 10 deg in 0.3 s (cosine profile) after every 0.5 s still.
  Capture c;
  c.lidars.resize(1);
  c.lidars[0].name = "top";
  std::vector<std::pair<std::int64_t, std::int64_t>> truth;
  const std::int64_t period = 800 * kMs, still = 500 * kMs;
  const int stops = 6;
  auto yaw = [&](std::int64_t t) {
    const std::int64_t k = std::min<std::int64_t>(t / period, stops - 1);
    const double u = std::clamp(double(t - k * period - still) / double(period - still), 0.0, 1.0);
    return (double(k) + (k + 1 < stops ? 0.5 * (1.0 - std::cos(M_PI * u)) : 0.0)) * 10.0 * M_PI / 180.0;
  };
  for (std::int64_t t = 0; t < stops * period; t += 10 * kMs)
    c.base_poses.push_back({t, makeSE3(expSO3(Vec3(0, 0, yaw(t))), Vec3(1.0, 0.5, 0.0))});
  for (std::int64_t t = 0; t + 100 * kMs <= stops * period; t += 100 * kMs) {
    Scan s;
    s.stamp_ns = t;
    c.lidars[0].scans.push_back(s);
  }
  for (int k = 0; k < stops; ++k) truth.push_back({k * period, k * period + (k + 1 < stops ? still : period)});
  StopDetectionSettings sd;
  sd.motion = StopMotionSource::kPoses;
  const StopDetection d = detectStops(c, sd);
  EXPECT_EQ(d.motion, "poses");
  expectOneStopPerWindow(d.stops, truth);
  // Stop 1 is still on [800, 1300] ms. The step 700 -> 800 ends the turn, so scan 800 (still
  // itself) has a moving neighbour and is left out; scans 900..1200 remain (the step 1200 -> 1300
  // is still, the turn starts at 1300), and the window ends where scan 1300 starts.
  ASSERT_GE(d.stops.size(), 2u);
  EXPECT_EQ(d.stops[1].first_scan, 9u);
  EXPECT_EQ(d.stops[1].last_scan, 12u);
  EXPECT_EQ(d.stops[1].from_ns, 900 * kMs);
  EXPECT_EQ(d.stops[1].to_ns, 1300 * kMs);
  EXPECT_EQ(d.stops[1].stamp_ns, 1000 * kMs);
  // Thresholds above the turn per scan merge every stop into one: the test above would see it.
  sd.still_angle_deg = 20.0;
  sd.still_distance_m = 1.0;
  EXPECT_EQ(detectStops(c, sd).stops.size(), 1u);
  // No pose: a named error.
  Capture none = c;
  none.base_poses.clear();
  EXPECT_THROW(detectStops(none, sd), Error);
}

TEST(StopDetection, FromTheBaseLidarOnARecordedStopAndGoSweep) {
  const sim::SimulationResult sim = sim::simulate(recordedSweep(5, 12.0));
  ASSERT_TRUE(sim.ok) << sim.message;
  ASSERT_EQ(sim.stop_windows_ns.size(), 5u);
  // The recording has scans while moving: more base scans than stops x still scans.
  EXPECT_EQ(sim.lidars[0].scans.size(), 50u);
  const auto truth = sim.stop_windows_ns;
  const Capture c = captureOf(sim, false);
  StopDetectionSettings sd;
  sd.enabled = true;
  const auto t0 = std::chrono::steady_clock::now();
  const StopDetection d = detectStops(c, sd, 2);
  std::printf("lidar stop detection: %zu base scans in %.2f s (2 threads)\n", c.lidars[0].scans.size(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  EXPECT_EQ(d.motion, "lidar");
  EXPECT_EQ(d.failed_registrations, 0u);
  double still_max = 0.0, moving_min = 1e9;
  for (std::size_t i = 0; i < d.step_rotation_deg.size(); ++i) {
    // True motion of step i: does [stamp_i, stamp_i+1 + scan] touch a move?
    const std::int64_t a = c.lidars[0].scans[i].stamp_ns, b = c.lidars[0].scans[i + 1].stamp_ns + 100 * kMs;
    bool in_window = false;
    for (const auto& [f, t] : truth) in_window = in_window || (a >= f && b <= t);
    if (in_window) still_max = std::max(still_max, d.step_rotation_deg[i]);
    else moving_min = std::min(moving_min, d.step_rotation_deg[i]);
  }
  std::printf("lidar steps: still max %.4f deg, moving min %.4f deg (threshold %.3f)\n", still_max, moving_min,
              sd.still_angle_deg);
  EXPECT_LT(still_max, sd.still_angle_deg);
  expectOneStopPerWindow(d.stops, truth);
}

TEST(StopDetection, IntegratesTheScansWhollyInsideEachStop) {
  sim::SimulationResult sim = sim::simulate(recordedSweep(3, 15.0));
  ASSERT_TRUE(sim.ok) << sim.message;
  const auto truth = sim.stop_windows_ns;
  const SE3 T_B_left = sim.lidar("left")->T_B_L;
  Capture c = captureOf(sim, true);
  const Capture raw = c;
  StopDetectionSettings sd;
  sd.enabled = true;
  sd.max_scans = 0;
  StopDetection d = detectStops(c, sd);
  ASSERT_EQ(d.stops.size(), 3u);
  const Capture out = integrateStops(c, &d, sd);
  ASSERT_EQ(out.lidars.size(), 2u);
  for (std::size_t k = 0; k < out.lidars.size(); ++k) {
    ASSERT_EQ(out.lidars[k].scans.size(), 3u) << k;
    for (std::size_t j = 0; j < 3; ++j) {
      const Scan& s = out.lidars[k].scans[j];
      EXPECT_EQ(s.stamp_ns, d.stops[j].stamp_ns);
      EXPECT_FALSE(s.hasTime());
      // Exactly the raw scans that start and end (stamp + last point time) inside the window.
      std::size_t n = 0;
      int count = 0;
      for (const Scan& r : raw.lidars[k].scans) {
        const double end = double(r.stamp_ns) + 1e9 * double(*std::max_element(r.time_s.begin(), r.time_s.end()));
        if (r.stamp_ns >= d.stops[j].from_ns && end <= double(d.stops[j].to_ns) + 0.5) n += r.size(), ++count;
      }
      EXPECT_EQ(s.size(), n) << k << " " << j;
      EXPECT_EQ(d.stops[j].scans[k], count);
      EXPECT_GE(count, 3) << k << " " << j;
      EXPECT_EQ(s.label.size(), s.size());
    }
  }
  // The integrated points are static: every labelled point of `left` lies on its plane at the
  // stop's true pose within a few noise sigmas (a scan from the motion would sit centimetres off).
  const sim::SimulatedLidar* left = sim.lidar("left");
  for (std::size_t j = 0; j < 3; ++j) {
    const Scan& s = out.lidars[1].scans[j];
    const SE3 T_W_L = sim.T_W_B(s.stamp_ns) * T_B_left;
    double worst = 0.0;
    for (Eigen::Index i = 0; i < s.points.cols(); ++i) {
      const sim::ScenePlane* p = sim.plane(s.label[static_cast<std::size_t>(i)]);
      if (!p) continue;
      const Vec3 q = T_W_L * s.points.col(i).cast<double>();
      const double sigma = left->range_sigma_m + q.norm() * left->angle_sigma_deg * M_PI / 180.0;
      worst = std::max(worst, std::abs(p->normal.dot(q) - p->offset) / sigma);
    }
    EXPECT_LT(worst, 8.0) << "stop " << j;
  }
  // max_scans keeps the middle ones.
  sd.max_scans = 2;
  StopDetection d2 = detectStops(raw, sd);
  const Capture two = integrateStops(raw, &d2, sd);
  for (const DetectedStop& s : d2.stops) EXPECT_EQ(s.scans[0], 2);
  const std::size_t first = d2.stops[0].first_scan, count = d2.stops[0].last_scan - first + 1;
  ASSERT_GE(count, 3u);
  const std::size_t mid = first + (count - 2) / 2;
  EXPECT_EQ(two.lidars[0].scans[0].size(), raw.lidars[0].scans[mid].size() + raw.lidars[0].scans[mid + 1].size());
}

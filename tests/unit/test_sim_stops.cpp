// Simulator options for hard captures: explicit / gapped stop angles and a rig re-based on
// another lidar with some lidars left out.
#include <gtest/gtest.h>

#include <cmath>

#include "rigcal/sim/simulator.h"

using namespace rigcal;
using namespace rigcal::sim;

namespace {
constexpr double kDeg = M_PI / 180.0;
}  // namespace

TEST(SimStops, GapAnglesAreUniformExceptOneStep) {
  const std::vector<double> a = stopAnglesWithGap(6, 15.0, 45.0, 2);
  const std::vector<double> expected = {0.0, 15.0, 30.0, 75.0, 90.0, 105.0};
  ASSERT_EQ(a.size(), expected.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_DOUBLE_EQ(a[i], expected[i]) << i;
  EXPECT_TRUE(stopAnglesWithGap(1, 15.0, 45.0, 0).empty());
  EXPECT_TRUE(stopAnglesWithGap(6, 15.0, 45.0, 5).empty());  // no step after the last stop
  EXPECT_TRUE(stopAnglesWithGap(6, 15.0, 45.0, -1).empty());
  EXPECT_TRUE(stopAnglesWithGap(6, 0.0, 45.0, 2).empty());
  EXPECT_TRUE(stopAnglesWithGap(6, 15.0, 0.0, 2).empty());
}

TEST(SimStops, ExplicitStopAnglesDriveTheTurntable) {
  SimulationSettings s;
  s.rig = builtinRig("car-roof-4");
  s.sweep.stops = 24;  // ignored: the list decides
  s.sweep.stop_angles_deg = {5.0, 12.0, 20.0, 65.0, 70.0};
  s.sweep.wobble_deg = 0.0;
  s.seed = 3;
  const SimulationResult r = simulate(s);
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_EQ(r.keyframe_stamps_ns.size(), 5u);
  EXPECT_EQ(r.trajectory.stopCount(), 5);
  for (const SimulatedLidar& l : r.lidars) EXPECT_EQ(l.scans.size(), 5u) << l.name;
  for (std::size_t j = 0; j < 5; ++j) {
    // Angles relative to the first stop; no wobble: a pure yaw about the vertical axis.
    EXPECT_NEAR(r.trajectory.stopYawDeg(static_cast<int>(j)), s.sweep.stop_angles_deg[j] - 5.0, 1e-12);
    const SE3 T = r.T_W_B(r.keyframe_stamps_ns[j]);
    EXPECT_NEAR(rotationDistance(T, SE3::Identity()) / kDeg, s.sweep.stop_angles_deg[j] - 5.0, 1e-9) << j;
    if (j > 0) {
      const SE3 step = r.T_W_B(r.keyframe_stamps_ns[j - 1]).inverse() * T;
      EXPECT_NEAR(rotationDistance(step, SE3::Identity()) / kDeg,
                  s.sweep.stop_angles_deg[j] - s.sweep.stop_angles_deg[j - 1], 1e-9) << j;
    }
  }
  // Uniform stops are unchanged by the option's existence.
  SimulationSettings u = s;
  u.sweep.stop_angles_deg.clear();
  u.sweep.stops = 4;
  const SimulationResult ru = simulate(u);
  ASSERT_TRUE(ru.ok);
  EXPECT_NEAR(rotationDistance(ru.T_W_B(ru.keyframe_stamps_ns[1]), SE3::Identity()) / kDeg, 90.0, 1e-9);
}

TEST(SimStops, SelectLidarsRebasesAndExcludes) {
  const Rig rig = builtinRig("mid100-avia");
  std::string error;
  const Rig r = selectLidars(rig, "mid_left", {"avia"}, &error);
  ASSERT_EQ(r.lidars.size(), 3u) << error;
  EXPECT_TRUE(error.empty());
  EXPECT_EQ(r.base_lidar, "mid_left");
  std::string why;
  EXPECT_TRUE(r.isValid(&why)) << why;
  EXPECT_LT(r.index("avia"), 0);
  const SE3 T_B_left = rig.lidars[static_cast<std::size_t>(rig.index("mid_left"))].T_B_L;
  for (const RigLidar& l : r.lidars) {
    const RigLidar& orig = rig.lidars[static_cast<std::size_t>(rig.index(l.name))];
    // The same physical rig: T_left_L = T_B_left^-1 T_B_L.
    EXPECT_TRUE(l.T_B_L.isApprox(T_B_left.inverse() * orig.T_B_L, 1e-12)) << l.name;
    EXPECT_GE(l.clock_offset_s, 0.0);
    EXPECT_LT(l.clock_offset_s, l.model.scan_period_s);
  }
  EXPECT_EQ(r.lidars[static_cast<std::size_t>(r.index("mid_left"))].clock_offset_s, 0.0);
  EXPECT_TRUE(selectLidars(rig, "nope", {}, &error).lidars.empty());
  EXPECT_NE(error.find("nope"), std::string::npos);
  EXPECT_TRUE(selectLidars(rig, "avia", {"avia"}, &error).lidars.empty());
  EXPECT_TRUE(selectLidars(rig, "", {"lidar9"}, &error).lidars.empty());
  EXPECT_EQ(selectLidars(rig, "", {}).base_lidar, "mid_center");
}

TEST(SimStops, RecordedBetweenStopsScansWhileTheTurntableMoves) {
  SimulationSettings s;
  std::string why;
  s.rig = selectLidars(builtinRig("car-roof-4"), "", {"left", "right"}, &why);
  s.sweep.stops = 3;
  s.sweep.sweep_angle_deg = 45.0;
  s.sweep.wobble_deg = 1.0;
  s.sweep.record_between_stops = true;
  s.sweep.stop_interval_s = 1.0;
  s.sweep.move_s = 0.4;
  s.seed = 4;
  s.num_threads = 2;
  const SimulationResult r = simulate(s);
  ASSERT_TRUE(r.ok) << r.message;
  // Back-to-back scans over the whole 3 s, not one per stop.
  for (const SimulatedLidar& l : r.lidars) {
    // Every scan that ends within the 3 s: from the lidar's clock offset, 0.1 s apart.
    EXPECT_EQ(l.scans.size(), static_cast<std::size_t>(std::floor((3.0 - l.clock_offset_s) / 0.1 + 1e-9))) << l.name;
    for (const Scan& scan : l.scans) EXPECT_TRUE(scan.hasTime()) << l.name;
  }
  ASSERT_EQ(r.stop_windows_ns.size(), 3u);
  ASSERT_EQ(r.keyframe_stamps_ns.size(), 3u);
  const Trajectory& tr = r.trajectory;
  for (int k = 0; k < 3; ++k) {
    const auto [from, to] = r.stop_windows_ns[static_cast<std::size_t>(k)];
    EXPECT_EQ(from, tr.stampNs(k * 1.0));
    EXPECT_EQ(to, tr.stampNs(k * 1.0 + (k < 2 ? 0.6 : 1.0)));
    // Still over the window, at the stop's yaw; the keyframe inside it.
    const SE3 T0 = r.T_W_B(from), T1 = r.T_W_B(to), Tm = r.T_W_B((from + to) / 2);
    EXPECT_LT(rotationDistance(T0, T1), 1e-12) << k;
    EXPECT_LT(translationDistance(T0, Tm), 1e-12) << k;
    EXPECT_GE(r.keyframe_stamps_ns[static_cast<std::size_t>(k)], from);
    EXPECT_LE(r.keyframe_stamps_ns[static_cast<std::size_t>(k)] + 100'000'000, to);
    if (k > 0) {
      // The step between stops is the stop yaw difference; half way through the move the rig is
      // half way (cosine profile: w(0.5) = 0.5) in yaw.
      const SE3 prev = r.T_W_B(r.stop_windows_ns[static_cast<std::size_t>(k - 1)].first);
      const double step = rotationDistance(prev, T0) / kDeg;
      EXPECT_NEAR(step, 15.0, 0.5) << k;  // yaw 15 deg plus the wobble change
      const SE3 half = r.T_W_B(tr.stampNs((k - 1) * 1.0 + 0.6 + 0.2));
      EXPECT_GT(rotationDistance(prev, half) / kDeg, 0.3 * step) << k;
      EXPECT_LT(rotationDistance(prev, half) / kDeg, 0.7 * step) << k;
    }
  }
  // Off by default: the jumping stop-and-go, one scan per stop.
  SimulationSettings j = s;
  j.sweep.record_between_stops = false;
  const SimulationResult rj = simulate(j);
  ASSERT_TRUE(rj.ok);
  EXPECT_EQ(rj.lidars[0].scans.size(), 3u);
  EXPECT_TRUE(rj.stop_windows_ns.empty());
  // move_s must fit in the stop interval.
  s.sweep.move_s = 1.0;
  EXPECT_FALSE(simulate(s).ok);
}

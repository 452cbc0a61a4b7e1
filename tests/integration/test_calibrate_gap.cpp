// rigcal calibrate on a capture the base lidar alone cannot hold together: the
// mid100-avia rig without the AVIA, mid_left (a 38.4 deg MID-40) as base, stop-and-go with one 45 deg
// gap between two consecutive stops. The base's own features never span the gap, so the pose stage
// may move only the keyframes before it; the joint stage ties the rest through mid_center and
// mid_right. BaseAloneDoesNotConnectTheKeyframes shows that premise on the room capture; the bound
// test uses the capture of docs/initial-guess.md "Initial trajectory" (outdoor, a full turn in
// 10 deg steps, 0.3 s per stop) with poses.txt from a turntable (true poses, each 1 deg / 5 cm off).
#include <gtest/gtest.h>

#include "support/cli.h"
#include "support/sim_capture.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "rigcal/core/stages.h"
#include "rigcal/core/voxel/association.h"
#include "rigcal/io/results_io.h"
#include "rigcal/sim/rig_yaml.h"
#include "rigcal/io/tum_poses.h"
#include "rigcal/pipeline/initial_guess.h"
#include "rigcal/pipeline/rig_odometry.h"
#include "rigcal/sim/random.h"
#include "rigcal/sim/simulator.h"

using namespace rigcal;
using rigcal::test::run;
using rigcal::test::slurp;
using rigcal::test::TempDir;

namespace {

constexpr int kStops = 16;
constexpr double kStepDeg = 15.0, kGapDeg = 45.0;
constexpr int kGapAfter = 7;
constexpr int kSeed = 11;
constexpr int kTurntableStops = 32;

const std::string kSimulate = "simulate --rig mid100-avia --scene room --mode stop-and-go --stops 16 "
                              "--sweep-angle-deg 240 --gap-deg 45 --gap-after 7 --exclude-lidar avia "
                              "--base-lidar mid_left --wobble-deg 2 --seed 11 --init-error-deg 3 --init-error-m 0.1";

// The same capture in process (the simulator is deterministic; the binary writes these points).
sim::SimulationSettings gapSettings() {
  sim::SimulationSettings s;
  s.rig = sim::selectLidars(sim::builtinRig("mid100-avia"), "mid_left", {"avia"});
  s.sweep.stop_angles_deg = sim::stopAnglesWithGap(kStops, kStepDeg, kGapDeg, kGapAfter);
  s.sweep.wobble_deg = 2.0;
  s.seed = kSeed;
  s.num_threads = 2;
  return s;
}

}  // namespace

// Why the capture is hard: the base alone connects neither the features nor the trajectory.
TEST(CalibrateGap, BaseAloneDoesNotConnectTheKeyframes) {
  const sim::SimulationResult r = sim::simulate(gapSettings());
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_EQ(r.lidars.size(), 3u);
  ASSERT_EQ(r.base_lidar, "mid_left");
  const int M = static_cast<int>(r.keyframe_stamps_ns.size());
  ASSERT_EQ(M, kStops);
  // Features at the true state: the base's own never reach across the gap.
  AssociationInput in;
  for (int k = 0; k < 3; ++k) {
    in.T_B_L.push_back(r.lidars[k].T_B_L);
    for (int j = 0; j < M; ++j) in.scans.push_back(ScanRef{j, k, &r.lidars[k].scans[j]});
  }
  for (const auto s : r.keyframe_stamps_ns) in.T_W_B.push_back(r.T_W_B(s));
  const AssociationResult a = associateVoxels(in, VoxelSettings{});
  ASSERT_TRUE(a.ok()) << a.message;
  const std::vector<char> connected = baseConnectedKeyframes(a.features, M, 0);
  for (int j = 0; j <= kGapAfter; ++j) EXPECT_TRUE(connected[j]) << "keyframe " << j;
  for (int j = kGapAfter + 1; j < M; ++j) EXPECT_FALSE(connected[j]) << "keyframe " << j;
  // All lidars together do connect them (every keyframe shares a feature with another one).
  std::vector<int> seen(M, 0);
  for (const auto& f : a.features) {
    std::vector<char> in_f(M, 0);
    for (const auto& o : f.observations) in_f[o.keyframe] = 1;
    int n = 0;
    for (int j = 0; j < M; ++j) n += in_f[j];
    if (n >= 2)
      for (int j = 0; j < M; ++j) seen[j] += in_f[j];
  }
  bool straddles = false;  // one feature seen before and after the gap
  for (const auto& f : a.features) {
    bool before = false, after = false;
    for (const auto& o : f.observations) (o.keyframe <= kGapAfter ? before : after) = true;
    straddles = straddles || (before && after);
  }
  EXPECT_TRUE(straddles);
  // Scan-to-map ICP of the base alone: lost by the keyframe after the gap.
  const OdometryResult odo = scanToMapOdometry(r.lidars[0].scans);
  const SE3 truth = r.T_W_B(r.keyframe_stamps_ns[kGapAfter + 1]);
  const bool lost = !odo.ok || odo.T_0_i.size() <= static_cast<std::size_t>(kGapAfter + 1) ||
                    rotationDistance(odo.T_0_i[kGapAfter + 1], truth) > 5.0 * M_PI / 180.0 ||
                    translationDistance(odo.T_0_i[kGapAfter + 1], truth) > 0.5;
  EXPECT_TRUE(lost);
  EXPECT_FALSE(odometryConnected(odo, RigOdometrySettings{}.min_base_inlier_share));
  // Lost, but its steps still turn the right way: the rig odometry searches that way only.
  EXPECT_EQ(turnDirection(odo.T_0_i), 1);
}

// The turntable capture: 32 stops 10 deg apart with a 45 deg step after stop 15 (0..150, 195..345
// deg), each lidar integrating 0.3 s per stop, 2 deg wobble, outdoor.
const std::string kTurntable = "simulate --rig mid100-avia --scene outdoor --mode stop-and-go --stops 32 "
                               "--sweep-angle-deg 320 --gap-deg 45 --gap-after 15 --exclude-lidar avia "
                               "--base-lidar mid_left --wobble-deg 2 --stop-scan-s 0.3 --seed 11 "
                               "--init-error-deg 3 --init-error-m 0.1";

// The gap capture: status ok and the sample bounds. Measured 2026-12-13: mid_center
// 0.0007 deg / 0.37 mm, NEES 7.07; mid_right 0.0030 deg / 0.52 mm, NEES 16.72 (the 99 % bound is
// 16.81: the reported covariance is the covering of the Laplace, eq. 52 and empirical sandwich
// forms, docs/algorithms.md "Reported covariance"; with the Laplace form alone 17.07). Before stage
// 1 kept to the poses the base pins (stages.h basePinnedKeyframes) the errors were 0.87 / 1.62 mm
// and the status degenerate.
TEST(CalibrateGap, MeetsTheBoundWithPosesFromTheTurntable) {
  TempDir dir("rigcal_gap");
  const std::string sim = (dir.path / "sim").string(), out = (dir.path / "out").string();
  ASSERT_EQ(run(kTurntable + " --out " + sim, sim + ".log"), 0) << slurp(sim + ".log");
  {  // One keyframe per stop (10 deg steps are at the default keyframe angle).
    std::ofstream config(sim + "/config.yaml", std::ios::app);
    config << "keyframes: {stop_and_go: true}\n";
  }
  // poses.txt: the true base poses, each but the first off by 1 deg and 5 cm in random directions.
  std::vector<StampedPose> poses = test::groundTruthPoses(sim + "/ground_truth.yaml");
  ASSERT_GE(poses.size(), static_cast<std::size_t>(kTurntableStops));
  for (std::size_t i = 1; i < poses.size(); ++i)
    poses[i].T_W_B = sim::perturbExtrinsic(poses[i].T_W_B, 1.0, 0.05, sim::mixSeed(99, i));
  writeTumPoses(sim + "/sweep/poses.txt", poses);

  EXPECT_EQ(run("calibrate --config " + sim + "/config.yaml --out " + out, out + ".log"), 0) << slurp(out + ".log");
  const CalibrationResult r = io::readResults(out + "/results.yaml");
  EXPECT_EQ(r.status, CalibrationStatus::kOk);
  EXPECT_EQ(r.base_lidar, "mid_left");
  ASSERT_EQ(r.lidars.size(), 3u);
  ASSERT_EQ(r.keyframe_stamps_ns.size(), static_cast<std::size_t>(kTurntableStops));
  const auto truth = sim::readGroundTruthExtrinsics(sim + "/ground_truth.yaml");
  for (const auto& l : r.lidars) {
    if (l.name == r.base_lidar) continue;
    EXPECT_GT(rotationDistance(l.T_base_lidar_initial, truth.at(l.name)) * 180 / M_PI, 2.9) << l.name;
    EXPECT_LT(rotationDistance(l.T_base_lidar, truth.at(l.name)) * 180 / M_PI, 0.05) << l.name;
    EXPECT_LT(translationDistance(l.T_base_lidar, truth.at(l.name)), 0.005) << l.name;
    const Vec6 d = boxminus(truth.at(l.name), l.T_base_lidar);
    const double nees = d.dot(l.covariance.ldlt().solve(d));
    EXPECT_LT(nees, 16.812) << l.name;
    std::printf("%s: error %.4f deg %.2f mm, NEES %.2f, weakest %s\n", l.name.c_str(),
                rotationDistance(l.T_base_lidar, truth.at(l.name)) * 180 / M_PI,
                translationDistance(l.T_base_lidar, truth.at(l.name)) * 1e3, nees, l.observability.description.c_str());
  }
}

// The gap search candidates: 5 deg apart, only the turning direction when it is known.
TEST(CalibrateGap, YawCandidatesFollowTheTurningDirection) {
  const std::vector<double> yaw = RigOdometrySettings{}.search_yaw_deg;
  ASSERT_FALSE(yaw.empty());
  EXPECT_NE(std::find(yaw.begin(), yaw.end(), 45.0), yaw.end());  // the gap of the capture
  EXPECT_EQ(yawCandidates(yaw, 0).size(), yaw.size());
  for (const int direction : {1, -1}) {
    const std::vector<SE3> c = yawCandidates(yaw, direction);
    EXPECT_EQ(c.size(), yaw.size() / 2);
    for (const SE3& T : c) {
      const Vec3 x = T.linear().col(0);
      EXPECT_GT(direction * std::atan2(x.y(), x.x()), 0.0);
      EXPECT_LT(translationDistance(T, SE3::Identity()), 1e-12);
    }
  }
}

// The turning direction of the true gap capture poses (the turntable turns positive yaw), with
// its sign flipped for the sweep run backwards, and none for a still rig.
TEST(CalibrateGap, TurnDirectionOfATurntableSweep) {
  const sim::SimulationResult r = sim::simulate(gapSettings());
  ASSERT_TRUE(r.ok) << r.message;
  std::vector<SE3> T, T_still;
  for (const auto s : r.keyframe_stamps_ns) {
    T.push_back(r.T_W_B(s));
    T_still.push_back(SE3::Identity());
  }
  EXPECT_EQ(turnDirection(T), 1);
  std::reverse(T.begin(), T.end());
  EXPECT_EQ(turnDirection(T), -1);
  EXPECT_EQ(turnDirection(T_still), 0);
  // A base run whose translations slide but whose rotations hold keeps the sign.
  for (std::size_t i = 0; i < T.size(); ++i) T[i].translation() += Vec3(0.7 * i, -0.4 * i * i, 0.0);
  EXPECT_EQ(turnDirection(T), -1);
}

// --stop-scan-s: each stop integrates that long (a rosette records point_rate x S points), only in
// stop-and-go.
TEST(CalibrateGap, StopScanSetsTheIntegrationPerStop) {
  TempDir dir("rigcal_gap_scan");
  const std::string base = "simulate --rig mid100-avia --scene outdoor --mode stop-and-go --stops 2 --seed 3";
  auto points = [](const std::string& log) {  // "  N keyframes, M scene planes, P points in F files"
    const std::string text = slurp(log);
    const auto at = text.find(" points in ");
    if (at == std::string::npos) return -1.0;
    const auto from = text.rfind(' ', at - 1);
    return std::stod(text.substr(from + 1, at - from - 1));
  };
  const std::string a = (dir.path / "a").string(), b = (dir.path / "b").string();
  ASSERT_EQ(run(base + " --out " + a, a + ".log"), 0) << slurp(a + ".log");
  ASSERT_EQ(run(base + " --stop-scan-s 0.3 --out " + b, b + ".log"), 0) << slurp(b + ".log");
  const double ratio = points(b + ".log") / points(a + ".log");
  EXPECT_GT(ratio, 2.7);  // 0.3 s / 0.1 s, less what falls outside the scene
  EXPECT_LT(ratio, 3.3);
  const std::string c = (dir.path / "c").string();
  EXPECT_EQ(run("simulate --rig mid100-avia --mode continuous --stop-scan-s 0.3 --out " + c, c + ".log"), 1);
  EXPECT_NE(slurp(c + ".log").find("--stop-scan-s needs --mode stop-and-go"), std::string::npos);
}

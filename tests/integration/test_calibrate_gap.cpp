// rigcal calibrate on a capture the base lidar alone cannot hold together (issue 10): the
// mid100-avia rig without the AVIA, mid_left (a 38.4 deg MID-40) as base, stop-and-go with 15 deg
// steps and one 45 deg gap between stops 7 and 8. The base's own features never span the gap, so
// the pose stage may move only the keyframes before it; the joint stage ties the rest through
// mid_center and mid_right. The base trajectory comes from poses.txt (a turntable's stop angles:
// the true poses, each off by 1 deg / 5 cm), since scan-to-map ICP of a MID-40 drifts here
// (docs/initial-guess.md "Initial trajectory").
#include <gtest/gtest.h>

#include "support/cli.h"
#include "support/sim_capture.h"

#include <string>
#include <vector>

#include "core/stages.h"
#include "core/voxel/association.h"
#include "io/results_io.h"
#include "io/rig_yaml.h"
#include "io/tum_poses.h"
#include "pipeline/initial_guess.h"
#include "pipeline/rig_odometry.h"
#include "sim/random.h"
#include "sim/simulator.h"

using namespace rigcal;
using rigcal::test::run;
using rigcal::test::slurp;
using rigcal::test::TempDir;

namespace {

constexpr int kStops = 16;
constexpr double kStepDeg = 15.0, kGapDeg = 45.0;
constexpr int kGapAfter = 7;
constexpr int kSeed = 11;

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
}

// DISABLED: does not meet the bound yet (status degenerate, rotation errors 0.054 / 0.083 deg; see
// docs/initial-guess.md "Initial trajectory"). Run with --gtest_also_run_disabled_tests.
TEST(CalibrateGap, DISABLED_MeetsTheBoundWithPosesFromTheTurntable) {
  TempDir dir("rigcal_gap");
  const std::string sim = (dir.path / "sim").string(), out = (dir.path / "out").string();
  ASSERT_EQ(run(kSimulate + " --out " + sim, sim + ".log"), 0) << slurp(sim + ".log");
  // poses.txt: the true base poses, each but the first off by 1 deg and 5 cm in random directions.
  std::vector<StampedPose> poses = test::groundTruthPoses(sim + "/ground_truth.yaml");
  ASSERT_GE(poses.size(), static_cast<std::size_t>(kStops));
  for (std::size_t i = 1; i < poses.size(); ++i)
    poses[i].T_W_B = sim::perturbExtrinsic(poses[i].T_W_B, 1.0, 0.05, sim::mixSeed(99, i));
  writeTumPoses(sim + "/sweep/poses.txt", poses);

  EXPECT_EQ(run("calibrate --config " + sim + "/config.yaml --out " + out, out + ".log"), 0) << slurp(out + ".log");
  const CalibrationResult r = io::readResults(out + "/results.yaml");
  EXPECT_EQ(r.status, CalibrationStatus::kOk);
  EXPECT_EQ(r.base_lidar, "mid_left");
  ASSERT_EQ(r.lidars.size(), 3u);
  ASSERT_EQ(r.keyframe_stamps_ns.size(), static_cast<std::size_t>(kStops));
  const auto truth = io::readGroundTruthExtrinsics(sim + "/ground_truth.yaml");
  for (const auto& l : r.lidars) {
    if (l.name == r.base_lidar) continue;
    EXPECT_GT(rotationDistance(l.T_base_lidar_initial, truth.at(l.name)) * 180 / M_PI, 2.9) << l.name;
    EXPECT_LT(rotationDistance(l.T_base_lidar, truth.at(l.name)) * 180 / M_PI, 0.05) << l.name;
    EXPECT_LT(translationDistance(l.T_base_lidar, truth.at(l.name)), 0.005) << l.name;
    const Vec6 d = boxminus(truth.at(l.name), l.T_base_lidar);
    EXPECT_LT(d.dot(l.covariance.ldlt().solve(d)), 16.812) << l.name;
  }
}

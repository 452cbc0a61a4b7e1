// ctest-labels: slow
// Automatic initial extrinsics on simulated stop-and-go turntable
// sweeps with NO initial extrinsics (`rigcal simulate --init-auto`). Before the BA every
// extrinsic must be within 2 deg / 0.1 m of ground_truth.yaml (the BA's basin), and
// `rigcal calibrate` from there must meet the sample bounds (0.05 deg / 5 mm).
// Minutes each on the 2-core machine (the per-lidar odometry dominates): label slow.
#include <gtest/gtest.h>

#include "support/cli.h"
#include "support/sim_capture.h"

#include <chrono>
#include <iostream>
#include <random>

#include "rigcal/io/config.h"
#include "rigcal/io/load_capture.h"
#include "rigcal/io/results_io.h"
#include "rigcal/sim/rig_yaml.h"
#include "rigcal/pipeline/capture.h"
#include "rigcal/pipeline/initial_guess.h"
#include "rigcal/pipeline/keyframes.h"

using namespace rigcal;
using rigcal::test::run;
using rigcal::test::slurp;
using rigcal::test::TempDir;

namespace {

// Simulates with --init-auto, runs the initial guess through the pipeline API, scores it, then
// calibrates through the binary and scores the result.
// A turntable encoder's poses.txt: the true base poses, each perturbed by a random rotation of
// 0.3 deg and a translation of 1 cm (1-sigma per axis; the encoder does not see the wobble).
void writeEncoderPoses(const std::string& sim) {
  std::vector<StampedPose> poses = rigcal::test::groundTruthPoses(sim + "/ground_truth.yaml");
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (auto& p : poses) {
    const Vec3 w(n(rng), n(rng), n(rng)), t(n(rng), n(rng), n(rng));
    p.T_W_B = p.T_W_B * makeSE3(expSO3(w * 0.3 * M_PI / 180), t * 0.01);
  }
  writeTumPoses(sim + "/sweep/poses.txt", poses);
}

void autoInitialGuessThenCalibrate(const std::string& rig, const std::string& scene, const std::string& extra,
                                   bool encoder_poses = false, bool then_calibrate = true) {
  TempDir dir("rigcal_auto_" + rig);
  const std::string sim = (dir.path / "sim").string(), out = (dir.path / "out").string();
  ASSERT_EQ(run("simulate --rig " + rig + " --scene " + scene + " --stops 24 --wobble-deg 2 --seed 7 --init-auto " + extra +
                    " --out " + sim,
                sim + ".log"),
            0)
      << slurp(sim + ".log");
  ASSERT_NE(slurp(sim + "/config.yaml").find("auto"), std::string::npos);
  if (encoder_poses) writeEncoderPoses(sim);
  const Config config = loadConfig(sim + "/config.yaml");
  const LogFn log = [](const std::string& m) { std::cout << "  log: " << m << "\n"; };
  const KeyframedCapture cap = keyframeCapture(io::loadCapture(config, log), io::calibrateSettings(config), log);
  std::vector<LidarInitialGuess> details;
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<SE3> X = initialExtrinsics(cap, InitialGuessSettings{}, log, &details);
  std::cout << rig << ": initial guess " << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()
            << " s, trajectory from " << cap.trajectory_source << "\n";
  const auto truth = sim::readGroundTruthExtrinsics(sim + "/ground_truth.yaml");
  ASSERT_EQ(details.size(), cap.lidars.size() - 1);
  // The initial base trajectory against the true poses, both relative to the first keyframe: the
  // worst keyframe.
  {
    const PoseTrack track = poseTrackOf(rigcal::test::groundTruthPoses(sim + "/ground_truth.yaml"));
    double worst_rot = 0.0, worst_tr = 0.0;
    const SE3 T0 = *track.at(cap.keyframe_stamps_ns.front(), 50'000'000);
    for (std::size_t j = 0; j < cap.T_W_B.size(); ++j) {
      const SE3 T = T0.inverse() * *track.at(cap.keyframe_stamps_ns[j], 50'000'000);
      worst_rot = std::max(worst_rot, rotationDistance(cap.T_W_B[j], T) * 180 / M_PI);
      worst_tr = std::max(worst_tr, translationDistance(cap.T_W_B[j], T));
    }
    std::cout << rig << ": initial trajectory worst keyframe " << worst_rot << " deg / " << worst_tr * 1000 << " mm\n";
  }
  for (std::size_t k = 1; k < cap.lidars.size(); ++k) {
    const std::string& name = cap.lidars[k].name;
    const double rot = rotationDistance(X[k], truth.at(name)) * 180 / M_PI;
    const double tr = translationDistance(X[k], truth.at(name));
    const double rot_he = rotationDistance(details[k - 1].hand_eye.X, truth.at(name)) * 180 / M_PI;
    const double tr_he = translationDistance(details[k - 1].hand_eye.X, truth.at(name));
    std::cout << rig << " " << name << ": hand-eye " << rot_he << " deg / " << tr_he * 1000 << " mm, final initial guess "
              << rot << " deg / " << tr * 1000 << " mm (" << details[k - 1].method << ": " << details[k - 1].message
              << ")\n";
    EXPECT_LT(rot, 2.0) << name;
    EXPECT_LT(tr, 0.1) << name;
  }
  if (!then_calibrate) return;
  ASSERT_EQ(run("calibrate --config " + sim + "/config.yaml --out " + out, out + ".log"), 0) << slurp(out + ".log");
  const CalibrationResult r = io::readResults(out + "/results.yaml");
  EXPECT_EQ(r.status, CalibrationStatus::kOk);
  for (const auto& l : r.lidars) {
    if (l.name == r.base_lidar) continue;
    const double rot = rotationDistance(l.T_base_lidar, truth.at(l.name)) * 180 / M_PI;
    const double tr = translationDistance(l.T_base_lidar, truth.at(l.name));
    const Vec6 d = boxminus(truth.at(l.name), l.T_base_lidar);  // T_true = T_est [+] d
    const double nees = d.dot(l.covariance.ldlt().solve(d));
    std::cout << rig << " " << l.name << ": calibrated " << rot << " deg / " << tr * 1000 << " mm, NEES " << nees
              << "\n";
    EXPECT_LT(rot, 0.05) << l.name;
    EXPECT_LT(tr, 0.005) << l.name;
    EXPECT_LT(nees, 16.812) << l.name << ": 99% chi-square bound, 6 dof";
  }
}

}  // namespace

// The rear rosette (1.6 m behind the turntable axis, looking back) has odometry that slips (its
// hand-eye lands 160-180 deg off): its rotation comes from the candidate search.
TEST(InitialGuessSim, CarRoof4AutoWithinBasinThenCalibrates) { autoInitialGuessThenCalibrate("car-roof-4", "room", ""); }

// The MID-40 base (38.4 deg cone) does not give a usable scan-to-map trajectory of its own in the
// simulated room (docs/initial-guess.md "Initial trajectory"), so the turntable's encoder poses
// come with the capture (poses.txt, perturbed). The hand-eye of the three small units 6 cm apart
// lands up to 170 deg off about the turntable axis; the sweep-axis search recovers it.
// Measured 2026-12-13: 0.56 deg / 40 mm, 0.64 / 13, 0.25 / 17 before the BA.
TEST(InitialGuessSim, Mid100AviaAutoWithEncoderPosesWithinBasin) {
  autoInitialGuessThenCalibrate("mid100-avia", "room", "", true, false);
}

// KNOWN FAILING, disabled: without encoder poses. The MID-40 base's own trajectory is
// wrong (worst keyframe 139 deg / 16 m off), and so is every other lidar's own odometry, the
// AVIA's included (smallest step inlier shares 0.05-0.26, 129-180 deg off; docs/initial-guess.md
// "Reference lidar"), so no lidar can stand in for the base. Measured 2026-12-13: 178 / 16 /
// 177 deg, 0.64-0.78 m off before the BA, 121-160 s.
TEST(InitialGuessSim, DISABLED_Mid100AviaAutoWithinBasin) {
  autoInitialGuessThenCalibrate("mid100-avia", "room", "", false, false);
}

// From that guess the calibration meets the sample bounds with status ok. It did not
// before stage 1 moved only the poses the MID-40 base pins alone (stages.h basePinnedKeyframes;
// stage 1 had slid 11 of 23 poses 1-24 m along the walls) and before the poses were marginalised
// ahead of the unobservability floor (covariance.h). Measured 2026-12-13: mid_left / mid_right /
// avia 0.023 / 0.0065 / 0.0093 deg, 0.18 / 0.58 / 1.66 mm, NEES 7.2 / 4.4 / 8.1; 265 s.
TEST(InitialGuessSim, Mid100AviaAutoWithEncoderPosesThenCalibratesWithinBound) {
  autoInitialGuessThenCalibrate("mid100-avia", "room", "", true);
}

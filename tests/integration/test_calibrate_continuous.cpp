// ctest-labels: slow
// rigcal calibrate on a continuous sweep (the rig turns while every lidar scans): car-roof-4 in the
// room, `--mode continuous` (180 scans per lidar, everything else default), initial extrinsics
// 3 deg / 0.1 m off. Through the real binary: status ok, exit 0, every extrinsic within the
// sample_data bounds of 0.05 deg / 5 mm of the truth and NEES below the 99 % bound (with the
// point-noise covariance alone the NEES of this capture was 11 / 22 / 29 for left / right / rear:
// the measured terms of the reported covariance cover what the dense continuous scans share).
// The initial trajectory registers only about one scan per keyframe spacing (keyframe-only), the
// timed scans are deskewed for the BA and redone through the estimate; the log says both. The end
// to end time is printed (the target is 60 s on two cores; not asserted, the machine is shared).
#include <gtest/gtest.h>

#include "support/cli.h"

#include <cmath>
#include <cstdio>
#include <string>

#include "rigcal/io/results_io.h"
#include "rigcal/sim/rig_yaml.h"

using namespace rigcal;
using rigcal::test::run;
using rigcal::test::runCapture;
using rigcal::test::slurp;
using rigcal::test::TempDir;

namespace {
constexpr double kChi2_99_6dof = 16.812;
}

TEST(CalibrateContinuous, KeyframeOnlyTrajectoryAndDeskewMeetTheSampleBounds) {
  TempDir dir("rigcal_continuous");
  const std::string sim = (dir.path / "sim").string(), out = (dir.path / "out").string();
  ASSERT_EQ(run("simulate --rig car-roof-4 --scene room --mode continuous --init-error-deg 3 --init-error-m 0.1 --out " +
                    sim,
                sim + ".log"),
            0)
      << slurp(sim + ".log");
  const auto calibrate = runCapture("calibrate --config " + sim + "/config.yaml --out " + out + " --threads 2 2>&1");
  ASSERT_EQ(calibrate.exit_code, 0) << calibrate.out;
  std::printf("calibrate: %.1f s end to end\n", calibrate.seconds);
  // Keyframe-only: fewer scans registered than read; the deskew ran and was redone.
  EXPECT_NE(calibrate.out.find("scans done,"), std::string::npos) << calibrate.out;
  EXPECT_NE(calibrate.out.find("timed scans moved to their keyframe's pose"), std::string::npos);
  EXPECT_NE(calibrate.out.find("redone through the estimated extrinsics"), std::string::npos);

  const CalibrationResult r = io::readResults(out + "/results.yaml");
  EXPECT_EQ(r.status, CalibrationStatus::kOk);
  const auto truth = sim::readGroundTruthExtrinsics(sim + "/ground_truth.yaml");
  ASSERT_EQ(r.lidars.size(), truth.size());
  for (const auto& l : r.lidars) {
    if (l.name == r.base_lidar) continue;
    const SE3& T = truth.at(l.name);
    const double rot_deg = rotationDistance(l.T_base_lidar, T) * 180.0 / M_PI;
    const double trans_m = translationDistance(l.T_base_lidar, T);
    EXPECT_LT(rot_deg, 0.05) << l.name;
    EXPECT_LT(trans_m, 0.005) << l.name;
    const Vec6 d = boxminus(T, l.T_base_lidar);  // T_true = T_est [+] d
    const double nees = d.dot(l.covariance.ldlt().solve(d));
    std::printf("%-6s error %.4f deg %.2f mm, NEES %.2f (99%% bound %.1f)\n", l.name.c_str(), rot_deg, trans_m * 1e3,
                nees, kChi2_99_6dof);
    EXPECT_LT(nees, kChi2_99_6dof) << l.name;
  }
}

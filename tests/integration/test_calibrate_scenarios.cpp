// rigcal calibrate on re-simulated captures, through the binary: the basin (initial extrinsics
// 10 deg / 0.3 m off) reaches the same bounds as the sample; a `field` capture (ground only) is
// reported degenerate with exit code 3 and its files still written.
#include <gtest/gtest.h>

#include "support/cli.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "rigcal/io/results_io.h"
#include "rigcal/sim/rig_yaml.h"

using namespace rigcal;
namespace fs = std::filesystem;
using rigcal::test::run;
using rigcal::test::slurp;
using rigcal::test::TempDir;

namespace {


}  // namespace

TEST(CalibrateScenario, BasinFromTenDegreesThirtyCentimetres) {
  TempDir dir("rigcal_basin");
  const std::string sim = (dir.path / "sim").string(), out = (dir.path / "out").string();
  ASSERT_EQ(run("simulate --rig car-roof-4 --scene room --stops 24 --wobble-deg 2 --seed 7 "
                "--init-error-deg 10 --init-error-m 0.3 --out " + sim,
                sim + ".log"),
            0)
      << slurp(sim + ".log");
  ASSERT_EQ(run("calibrate --config " + sim + "/config.yaml --out " + out, out + ".log"), 0)
      << slurp(out + ".log");
  const CalibrationResult r = io::readResults(out + "/results.yaml");
  const auto truth = sim::readGroundTruthExtrinsics(sim + "/ground_truth.yaml");
  for (const auto& l : r.lidars) {
    if (l.name == r.base_lidar) continue;
    EXPECT_GT(rotationDistance(l.T_base_lidar_initial, truth.at(l.name)) * 180 / M_PI, 9.9) << l.name;
    EXPECT_LT(rotationDistance(l.T_base_lidar, truth.at(l.name)) * 180 / M_PI, 0.05) << l.name;
    EXPECT_LT(translationDistance(l.T_base_lidar, truth.at(l.name)), 0.005) << l.name;
    const Vec6 d = boxminus(truth.at(l.name), l.T_base_lidar);
    EXPECT_LT(d.dot(l.covariance.ldlt().solve(d)), 16.812) << l.name;
  }
}

TEST(CalibrateScenario, FieldCaptureIsDegenerateWithExitThree) {
  TempDir dir("rigcal_field");
  const std::string sim = (dir.path / "sim").string(), out = (dir.path / "out").string();
  ASSERT_EQ(run("simulate --rig car-roof-4 --scene field --stops 24 --seed 7 --init-error-deg 2 "
                "--init-error-m 0.05 --out " + sim,
                sim + ".log"),
            0);
  EXPECT_EQ(run("calibrate --config " + sim + "/config.yaml --out " + out, out + ".log"), 3)
      << slurp(out + ".log");
  const CalibrationResult r = io::readResults(out + "/results.yaml");
  EXPECT_EQ(r.status, CalibrationStatus::kDegenerate);
  bool named = false;
  for (const auto& l : r.lidars) named = named || !l.observability.ok;
  EXPECT_TRUE(named);
  EXPECT_NE(slurp(out + ".log").find("not"), std::string::npos);
}

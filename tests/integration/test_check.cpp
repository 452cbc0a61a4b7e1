// rigcal check through the binary: exit 0 on sample_data; exit 3 naming the rotation on a 40 deg
// sweep (and the config's `check` thresholds, --min-rotation-deg over them); exit 3 naming the
// unobservable extrinsic on a `field` capture (ground only).
// Measured: sample 0 (1-sigma <= 0.004 deg / 0.5 mm); 40 deg sweep 3 ("rotation covered only 27 deg
// about z"); field 3 (every lidar: 1-sigma of yaw ~100 deg, translation x/y ~10 m).
#include <gtest/gtest.h>

#include "support/cli.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>

using namespace std::string_literals;
namespace fs = std::filesystem;
using rigcal::test::run;
using rigcal::test::slurp;
using rigcal::test::TempDir;

namespace {


}  // namespace

TEST(Check, SampleDataIsSufficient) {
  TempDir dir("rigcal_check_sample");
  const std::string log = (dir.path / "check.log").string();
  EXPECT_EQ(run("check --config "s + RIGCAL_SOURCE_DIR + "/sample_data/config.yaml", log), 0) << slurp(log);
  const std::string text = slurp(log);
  std::cout << text;
  EXPECT_NE(text.find("sufficient"), std::string::npos);
  EXPECT_EQ(text.find("NOT sufficient"), std::string::npos);
  for (const char* name : {"top", "left", "right", "rear"}) EXPECT_NE(text.find(name), std::string::npos) << name;
}

TEST(Check, FortyDegreeSweepIsNotSufficient) {
  TempDir dir("rigcal_check_40");
  const std::string sim = (dir.path / "sim").string(), log = (dir.path / "check.log").string();
  ASSERT_EQ(run("simulate --rig car-roof-4 --scene room --stops 6 --sweep-angle-deg 40 --wobble-deg 2 --seed 7 "
                "--init-error-deg 2 --init-error-m 0.05 --out " + sim,
                sim + ".log"),
            0)
      << slurp(sim + ".log");
  EXPECT_EQ(run("check --config " + sim + "/config.yaml", log), 3) << slurp(log);
  const std::string text = slurp(log);
  std::cout << text;
  EXPECT_NE(text.find("NOT sufficient"), std::string::npos);
  // The turn is about z; what it covered is reported (about 33 deg: 5 steps of 40/6).
  EXPECT_NE(text.find("rotation covered only"), std::string::npos);
  EXPECT_NE(text.find("deg about z; sweep at least 180 deg"), std::string::npos);

  // The thresholds of the config's section `check`: 20 deg is covered, a million planes are not.
  {
    std::ofstream cfg(sim + "/config.yaml", std::ios::app);
    cfg << "check:\n  min_rotation_deg: 20\n  min_planes: 1000000\n";
  }
  const std::string log2 = (dir.path / "check2.log").string();
  EXPECT_EQ(run("check --config " + sim + "/config.yaml", log2), 3) << slurp(log2);
  const std::string text2 = slurp(log2);
  EXPECT_EQ(text2.find("rotation covered only"), std::string::npos) << text2;
  EXPECT_NE(text2.find("plane features found (need 1000000)"), std::string::npos) << text2;
  // --min-rotation-deg overrides the config's.
  const std::string log3 = (dir.path / "check3.log").string();
  EXPECT_EQ(run("check --min-rotation-deg 200 --config " + sim + "/config.yaml", log3), 3) << slurp(log3);
  EXPECT_NE(slurp(log3).find("deg about z; sweep at least 200 deg"), std::string::npos) << slurp(log3);
}

TEST(Check, FieldCaptureIsNotSufficient) {
  TempDir dir("rigcal_check_field");
  const std::string sim = (dir.path / "sim").string(), log = (dir.path / "check.log").string();
  ASSERT_EQ(run("simulate --rig car-roof-4 --scene field --stops 24 --seed 7 --init-error-deg 2 "
                "--init-error-m 0.05 --out " + sim,
                sim + ".log"),
            0)
      << slurp(sim + ".log");
  EXPECT_EQ(run("check --config " + sim + "/config.yaml", log), 3) << slurp(log);
  const std::string text = slurp(log);
  std::cout << text;
  EXPECT_NE(text.find("NOT sufficient"), std::string::npos);
  // Ground only: the extrinsics are not observable (and scan-to-map ICP cannot follow the yaw on a
  // plane, so the base trajectory also under-reports the turn; that reason may appear as well).
  EXPECT_NE(text.find("predicted 1-sigma above the limits"), std::string::npos);
  EXPECT_NE(text.find("is not observable from this capture"), std::string::npos);
}

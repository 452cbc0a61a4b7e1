// isValid of the settings structs: the defaults are valid; one field out of range is named in
// *why with its path through the nesting; calibrate and checkCapture refuse invalid settings
// with a kUsage error before doing any work.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

#include "rigcal/core/calibrate_settings.h"
#include "rigcal/core/error.h"
#include "rigcal/core/noise_estimate.h"
#include "rigcal/pipeline/calibrate.h"
#include "rigcal/pipeline/check.h"

using namespace rigcal;

namespace {

/// A default CalibrateSettings with one change: isValid must fail naming `expected`.
void expectInvalid(const std::function<void(CalibrateSettings&)>& change, const std::string& expected) {
  CalibrateSettings s;
  change(s);
  std::string why;
  EXPECT_FALSE(s.isValid(&why)) << expected;
  EXPECT_NE(why.find(expected), std::string::npos) << "why:      " << why << "\nexpected: " << expected;
  EXPECT_FALSE(s.isValid());  // *why is optional
}

}  // namespace

TEST(SettingsValid, DefaultsAreValid) {
  // Named objects, not temporaries: GCC 12 warns (-Wmaybe-uninitialized) on the std::function of
  // a value-initialised temporary.
  const CalibrateSettings calibrate_settings;
  const ScheduleSettings schedule;
  const StageSettings stage;
  const RobustSettings robust;
  const CovarianceSettings covariance;
  const NoiseLevelSettings noise;
  const CheckSettings check;
  std::string why;
  EXPECT_TRUE(calibrate_settings.isValid(&why)) << why;
  EXPECT_TRUE(schedule.isValid(&why)) << why;
  EXPECT_TRUE(stage.isValid(&why)) << why;
  EXPECT_TRUE(robust.isValid(&why)) << why;
  EXPECT_TRUE(covariance.isValid(&why)) << why;
  EXPECT_TRUE(noise.isValid(&why)) << why;
  EXPECT_TRUE(check.isValid(&why)) << why;
}

TEST(SettingsValid, EveryNestedStructIsChecked) {
  expectInvalid([](CalibrateSettings& s) { s.num_threads = 0; }, "num_threads must be >= 1 (is 0)");
  expectInvalid([](CalibrateSettings& s) { s.schedule.rounds = 0; }, "schedule.rounds must be >= 1 (is 0)");
  expectInvalid([](CalibrateSettings& s) { s.schedule.stages.clear(); }, "schedule.stages must be at least one stage");
  expectInvalid([](CalibrateSettings& s) { s.schedule.stage.lm.max_iterations = 0; },
                "schedule.stage.lm.max_iterations must be >= 1");
  expectInvalid([](CalibrateSettings& s) { s.schedule.stage.robust.scale = -1.0; },
                "schedule.stage.robust.scale must be > 0 (is -1)");
  expectInvalid([](CalibrateSettings& s) { s.schedule.stage.noise_sigma_m = {0.02, 0.0}; },
                "schedule.stage.noise_sigma_m must be > 0 for every lidar (is 0)");
  expectInvalid([](CalibrateSettings& s) { s.schedule.stage.pose_stage_max_stddev_m = 0.0; },
                "schedule.stage.pose_stage_max_stddev_m must be > 0");
  expectInvalid([](CalibrateSettings& s) { s.association.max_depth = -1; }, "association.max_depth must be in [0, 16]");
  expectInvalid([](CalibrateSettings& s) { s.covariance.max_stddev_rotation_deg = 0.0; },
                "covariance.max_stddev_rotation_deg must be > 0 (is 0)");
  expectInvalid([](CalibrateSettings& s) { s.covariance.max_stddev_translation_m = std::nan(""); },
                "covariance.max_stddev_translation_m must be > 0");
  expectInvalid([](CalibrateSettings& s) { s.covariance.relative_eigen_floor = 1.0; },
                "covariance.relative_eigen_floor must be in [0, 1) (is 1)");
  expectInvalid([](CalibrateSettings& s) { s.keyframes.angle_deg = 0.0; }, "keyframes.angle_deg must be > 0");
  expectInvalid([](CalibrateSettings& s) { s.trajectory.odometry.icp.max_iterations = 0; },
                "trajectory.odometry.icp.max_iterations must be >= 1");
  expectInvalid([](CalibrateSettings& s) { s.initial_guess.hand_eye.max_pairs = 1; },
                "initial_guess.hand_eye.max_pairs must be >= 2 (is 1)");
  expectInvalid([](CalibrateSettings& s) { s.initial_guess.overlap_icp.trimmed_fraction = 0.0; },
                "initial_guess.overlap_icp.trimmed_fraction must be in (0, 1]");
}

TEST(SettingsValid, NoiseLevelSettings) {
  NoiseLevelSettings s;
  std::string why;
  s.fallback_sigma_m = 0.0;
  EXPECT_FALSE(s.isValid(&why));
  EXPECT_NE(why.find("fallback_sigma_m must be > 0"), std::string::npos) << why;
  s = NoiseLevelSettings{};
  s.given_sigma_m = {0.0, -1.0, 0.01};  // <= 0: estimate that lidar's
  EXPECT_TRUE(s.isValid(&why)) << why;
  s.given_sigma_m.push_back(std::nan(""));
  EXPECT_FALSE(s.isValid(&why));
  EXPECT_NE(why.find("given_sigma_m"), std::string::npos) << why;
  s = NoiseLevelSettings{};
  s.min_redundancy = -1.0;
  EXPECT_FALSE(s.isValid(&why));
  EXPECT_NE(why.find("min_redundancy must be >= 0"), std::string::npos) << why;
}

TEST(SettingsValid, CheckSettingsNamesTheNestedCalibrate) {
  CheckSettings s;
  std::string why;
  s.min_planes = -1;
  EXPECT_FALSE(s.isValid(&why));
  EXPECT_NE(why.find("min_planes must be >= 0 (is -1)"), std::string::npos) << why;
  CheckSettings t;
  t.calibrate.covariance.max_stddev_rotation_deg = -0.1;
  EXPECT_FALSE(t.isValid(&why));
  EXPECT_NE(why.find("calibrate.covariance.max_stddev_rotation_deg must be > 0"), std::string::npos) << why;
}

TEST(SettingsValid, CalibrateAndCheckRefuseInvalidSettingsFirst) {
  // An empty capture would be a data error; invalid settings are reported before any work.
  CalibrateSettings s;
  s.schedule.rounds = 0;
  try {
    calibrate(Capture{}, s);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kUsage) << e.what();
    EXPECT_EQ(std::string(e.what()), "invalid settings: schedule.rounds must be >= 1 (is 0)");
  }
  CheckSettings c;
  c.calibrate.num_threads = 0;
  try {
    checkCapture(Capture{}, c);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kUsage) << e.what();
    EXPECT_EQ(std::string(e.what()), "invalid settings: calibrate.num_threads must be >= 1 (is 0)");
  }
}

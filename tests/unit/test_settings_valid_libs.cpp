// isValid of the settings structs outside CalibrateSettings: the rig problem, a lidar's point
// noise, the check thresholds, the simulator, GICP and the output files. The defaults are valid;
// one field out of range is refused with its name (and path through the nesting) in *why; the
// functions that take the settings refuse them before any work.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <string>

#include <unistd.h>

#include "rigcal/core/capture.h"
#include "rigcal/core/error.h"
#include "rigcal/core/rig.h"
#include "rigcal/core/settings/check_settings.h"
#include "rigcal/core/stages.h"
#include "rigcal/io/outputs.h"
#include "rigcal/pipeline/calibrate.h"
#include "rigcal/pipeline/check.h"
#include "rigcal/search/gicp.h"
#include "rigcal/sim/simulator.h"

using namespace rigcal;

namespace {

/// A default S with one change: isValid must fail with `expected` in *why.
template <typename S>
void expectRefused(const std::function<void(S&)>& change, const std::string& expected) {
  S s;
  std::string why;
  EXPECT_TRUE(s.isValid(&why)) << "the default is refused: " << why;
  change(s);
  why.clear();
  EXPECT_FALSE(s.isValid(&why)) << expected;
  EXPECT_NE(why.find(expected), std::string::npos) << "why:      " << why << "\nexpected: " << expected;
  EXPECT_FALSE(s.isValid());  // *why is optional
}

/// The message of the rigcal::Error (kind kUsage) that f throws; "" (and a failure) when none.
std::string usageError(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kUsage) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no error";
  return {};
}

}  // namespace

TEST(SettingsValidLibs, RigProblemSettings) {
  using S = RigProblemSettings;
  expectRefused<S>([](S& s) { s.gauge_keyframe = -1; }, "gauge_keyframe must be >= 0 (is -1)");
  expectRefused<S>([](S& s) { s.robust.scale = 0.0; }, "robust.scale must be > 0 (is 0)");
  expectRefused<S>([](S& s) { s.noise_sigma_m = {0.02, -0.01}; }, "noise_sigma_m must be > 0 for every lidar (is -0.01)");
  expectRefused<S>([](S& s) { s.noise_sigma_m = {std::nan("")}; }, "noise_sigma_m must be > 0 for every lidar");
  expectRefused<S>([](S& s) { s.num_threads = 0; }, "num_threads must be >= 1 (is 0)");
  // The problem refuses them when built, and vectors too short for its keyframes and lidars.
  const Features none;
  RigProblemSettings bad;
  bad.noise_sigma_m = {0.02, 0.0};
  EXPECT_NE(usageError([&] { RigProblem(none, 3, 2, bad); }).find("invalid settings: noise_sigma_m must be > 0"),
            std::string::npos);
  RigProblemSettings short_pose_free;
  short_pose_free.pose_free = {1, 1};
  EXPECT_NE(usageError([&] { RigProblem(none, 3, 2, short_pose_free); }).find("pose_free needs an entry per keyframe (3)"),
            std::string::npos);
  RigProblemSettings zero_threads;
  zero_threads.num_threads = 0;  // the problem has always taken 0 as one thread
  EXPECT_NO_THROW(RigProblem(none, 3, 2, zero_threads));
}

TEST(SettingsValidLibs, RigProblemSettingsOfAStage) {
  StageSettings stage;
  stage.robust.scale = 2.5;
  stage.noise_sigma_m = {0.01, 0.03};
  stage.num_threads = 3;
  stage.gauge_keyframe = 4;
  stage.pose_free = {1, 0};  // the stage's own: not copied
  const RigProblemSettings ps = rigProblemSettings(stage);
  EXPECT_EQ(ps.robust.scale, 2.5);
  EXPECT_EQ(ps.noise_sigma_m, stage.noise_sigma_m);
  EXPECT_EQ(ps.num_threads, 3);
  EXPECT_EQ(ps.gauge_keyframe, 4);
  EXPECT_TRUE(ps.pose_free.empty());
  EXPECT_TRUE(ps.extrinsic_free.empty());
  EXPECT_TRUE(ps.use_lidar.empty());
}

TEST(SettingsValidLibs, LidarNoiseSettings) {
  using S = LidarNoiseSettings;
  expectRefused<S>([](S& s) { s.range_sigma_m = 0.0; }, "range_sigma_m must be in (0, 10] (is 0)");
  expectRefused<S>([](S& s) { s.range_sigma_m = std::nan(""); }, "range_sigma_m must be in (0, 10]");
  expectRefused<S>([](S& s) { s.angle_sigma_deg = -0.1; }, "angle_sigma_deg must be in [0, 10] (is -0.1)");
  // calibrate and check refuse a capture whose configured noise is out of range, naming the lidar,
  // before the data is looked at (the lidar has no scans, a data error otherwise).
  Capture capture;
  capture.lidars.emplace_back();
  capture.lidars[0].name = "top";
  capture.lidars[0].noise = LidarNoiseSettings{};
  capture.lidars[0].noise->angle_sigma_deg = 11.0;
  const std::string expected = "invalid settings: lidars.top.noise.angle_sigma_deg must be in [0, 10] (is 11)";
  // Named settings, not temporaries: GCC 12 warns (-Wmaybe-uninitialized) on their std::function.
  const CalibrateSettings calibrate_settings;
  const CheckSettings check_settings;
  EXPECT_EQ(usageError([&] { calibrate(capture, calibrate_settings); }), expected);
  EXPECT_EQ(usageError([&] { checkCapture(capture, check_settings); }), expected);
}

TEST(SettingsValidLibs, CheckThresholds) {
  using S = CheckThresholds;
  expectRefused<S>([](S& s) { s.min_rotation_deg = -1.0; }, "min_rotation_deg must be >= 0 (is -1)");
  expectRefused<S>([](S& s) { s.min_rotation_deg = HUGE_VAL; }, "min_rotation_deg must be >= 0 (is inf)");
  expectRefused<S>([](S& s) { s.min_covisible_features = -2; }, "min_covisible_features must be >= 0 (is -2)");
  expectRefused<S>([](S& s) { s.min_planes = -1; }, "min_planes must be >= 0 (is -1)");
  // CheckSettings holds them: the same names, unprefixed.
  expectRefused<CheckSettings>([](CheckSettings& s) { s.min_covisible_features = -1; },
                               "min_covisible_features must be >= 0 (is -1)");
}

TEST(SettingsValidLibs, SimulatorSettings) {
  using S = sim::SimulationSettings;
  // The default has no rig: the rig's own message.
  {
    const S s;
    std::string why;
    EXPECT_FALSE(s.isValid(&why));
    EXPECT_FALSE(why.empty());
  }
  const auto refused = [&](const std::function<void(S&)>& change, const std::string& expected) {
    S s;
    s.rig = sim::builtinRig("car-roof-4");
    std::string why;
    EXPECT_TRUE(s.isValid(&why)) << why;
    change(s);
    EXPECT_FALSE(s.isValid(&why)) << expected;
    EXPECT_NE(why.find(expected), std::string::npos) << "why:      " << why << "\nexpected: " << expected;
    // simulate() refuses them with the same message.
    const sim::SimulationResult r = sim::simulate(s);
    EXPECT_FALSE(r.ok);
    EXPECT_EQ(r.message, why);
  };
  refused([](S& s) { s.scene.width_m = 0.0; }, "scene.width_m must be > 0 (is 0)");
  refused([](S& s) { s.sweep.stops = 0; }, "sweep.stops must be >= 1 (is 0)");
  refused([](S& s) { s.sweep.keyframe_every = 0; }, "sweep.keyframe_every must be >= 1 (is 0)");
  refused([](S& s) { s.sweep.stop_angles_deg = {0.0, std::nan("")}; }, "sweep.stop_angles_deg must be finite");
  refused(
      [](S& s) {
        s.sweep.mode = sim::SweepMode::kContinuous;
        s.sweep.rate_deg_s = 0.0;
      },
      "sweep.rate_deg_s must be > 0 (is 0)");
  refused([](S& s) { s.noise.scale = -1.0; }, "noise.scale must be >= 0 (is -1)");
  refused([](S& s) { s.errors.mixed_pixel_probability = 1.5; }, "errors.mixed_pixel_probability must be in [0, 1] (is 1.5)");
  refused([](S& s) { s.errors.warp_wavelength_m = 0.0; }, "errors.warp_wavelength_m must be > 0 (is 0)");
  refused([](S& s) { s.sweep.stop_interval_s = 0.01; }, "sweep.stop_interval_s must exceed every lidar's clock offset");
  // A rule of a mode is not applied to another mode.
  sim::SweepSettings loop;
  loop.mode = sim::SweepMode::kStopAndGo;
  loop.loop_radius_m = -1.0;
  EXPECT_TRUE(loop.isValid());
  loop.mode = sim::SweepMode::kVehicleLoop;
  std::string why;
  EXPECT_FALSE(loop.isValid(&why));
  EXPECT_NE(why.find("loop_radius_m must be > 0 (is -1)"), std::string::npos) << why;
  EXPECT_TRUE(sim::ErrorSettings::realistic().isValid(&why)) << why;
}

TEST(SettingsValidLibs, GicpSettings) {
  using S = GicpSettings;
  expectRefused<S>([](S& s) { s.max_iterations = 0; }, "max_iterations must be >= 1 (is 0)");
  expectRefused<S>([](S& s) { s.max_optimizer_iterations = -1; }, "max_optimizer_iterations must be >= 1 (is -1)");
  expectRefused<S>([](S& s) { s.max_correspondence_distance_m = 0.0; }, "max_correspondence_distance_m must be > 0 (is 0)");
  expectRefused<S>([](S& s) { s.rotation_epsilon = -1e-3; }, "rotation_epsilon must be >= 0 (is -0.001)");
  using C = GicpCovarianceSettings;
  expectRefused<C>([](C& s) { s.neighbors = 0; }, "neighbors must be >= 1 (is 0)");
  expectRefused<C>([](C& s) { s.epsilon = 0.0; }, "epsilon must be > 0 (is 0)");
  // The registration refuses them before PCL sees them.
  const Eigen::Matrix3Xf cloud = Eigen::Matrix3Xf::Random(3, 50);
  GicpSettings bad;
  bad.max_iterations = 0;
  EXPECT_EQ(usageError([&] { gicp(cloud, cloud, SE3::Identity(), bad); }),
            "invalid settings: max_iterations must be >= 1 (is 0)");
  GicpCovarianceSettings bad_covariance;
  bad_covariance.epsilon = -1.0;
  EXPECT_EQ(usageError([&] { gicpCloud(cloud, bad_covariance); }), "invalid settings: epsilon must be > 0 (is -1)");
  const GicpTarget target(gicpCloud(cloud));
  EXPECT_EQ(usageError([&] { target.align(gicpCloud(cloud), SE3::Identity(), bad); }),
            "invalid settings: max_iterations must be >= 1 (is 0)");
}

TEST(SettingsValidLibs, OutputSettings) {
  using S = io::OutputSettings;
  expectRefused<S>([](S& s) { s.integration.robot_name.clear(); }, "integration.robot_name must not be empty");
  expectRefused<S>([](S& s) { s.integration.frame_suffix = " base"; },
                   "integration.frame_suffix must not hold white space (is ' base')");
  expectRefused<S>([](S& s) { s.report.map_image_width_px = 0; }, "report.map_image_width_px must be in [16, 10000] (is 0)");
  expectRefused<S>([](S& s) { s.report.plane_voxel_m = -1.0; }, "report.plane_voxel_m must be > 0 (is -1)");
  expectRefused<S>([](S& s) { s.report.zoom_planes = -1; }, "report.zoom_planes must be >= 0 (is -1)");
  expectRefused<S>([](S& s) { s.report.max_plane_ratio = 0.0; }, "report.max_plane_ratio must be in (0, 1] (is 0)");
  expectRefused<S>([](S& s) { s.report.histogram_bins = 0; }, "report.histogram_bins must be >= 1 (is 0)");
  // writeOutputs refuses them before writing anything.
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("rigcal_test_settings_valid_outputs_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  io::OutputSettings bad;
  bad.report.histogram_bins = 0;
  EXPECT_EQ(usageError([&] { io::writeOutputs(CalibrationResult{}, MergedClouds{}, MergedClouds{}, dir.string(), bad); }),
            "invalid settings: report.histogram_bins must be >= 1 (is 0)");
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  std::filesystem::remove_all(dir);
}

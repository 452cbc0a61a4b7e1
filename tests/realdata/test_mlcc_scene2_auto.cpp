// ctest-labels: slow
// mlcc-scene2 (tests/realdata/test_mlcc_scene2.cpp) from `initial_extrinsic: auto`, with the
// sweep's poses.txt and without it, against the run from the config's start, through the rigcal
// binary.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include "rigcal/io/results_io.h"
#include "support/cli.h"

using namespace rigcal;
namespace fs = std::filesystem;

namespace {

const fs::path kData = fs::path(RIGCAL_SHARED_DATA_DIR) / "mlcc-scene2";

}  // namespace

// `initial_extrinsic: auto` for L0 and L2 with the sweep's poses.txt: the automatic guess must
// land in the basin of the config's start (the final results within 0.02 deg / 2 mm of each
// other) and report the same status. The MID-40 units' 38 deg cones share little between stops,
// so their own odometry slips and the rotations come from the surface-normal search.
TEST(MlccScene2, FromAutoWithItsPosesTheResultIsTheConfigsStarts) {
  ASSERT_TRUE(fs::exists(kData / "config.yaml")) << kData;
  test::TempDir tmp("rigcal_mlcc_scene2_auto");
  {
    std::ofstream(tmp.path / "auto.yaml") << "data: " << kData.string() << "\nposes: " << (kData / "poses.txt").string()
                                          << "\nbase_lidar: L1\nlidars:\n  L1: {}\n  L0: {initial_extrinsic: auto}\n"
                                             "  L2: {initial_extrinsic: auto}\ncapture: {mode: sweep}\n";
  }
  std::map<std::string, CalibrationResult> runs;
  std::map<std::string, int> codes;
  for (const auto& [name, config] : {std::pair<std::string, fs::path>{"config", kData / "config.yaml"},
                                     std::pair<std::string, fs::path>{"auto", tmp.path / "auto.yaml"}}) {
    const fs::path out = tmp.path / name;
    const auto t0 = std::chrono::steady_clock::now();
    codes[name] = test::run("calibrate --config " + config.string() + " --out " + out.string(),
                            (tmp.path / (name + ".log")).string());
    std::printf("%s: exit %d, %.1f s end to end\n", name.c_str(), codes[name],
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    ASSERT_TRUE(fs::exists(out / "results.yaml")) << test::slurp((tmp.path / (name + ".log")).string());
    runs[name] = io::readResults((out / "results.yaml").string());
  }
  EXPECT_EQ(runs["auto"].status, runs["config"].status);
  EXPECT_EQ(codes["auto"], codes["config"]);
  ASSERT_EQ(runs["auto"].lidars.size(), runs["config"].lidars.size());
  for (std::size_t k = 0; k < runs["config"].lidars.size(); ++k) {
    const LidarResult& a = runs["auto"].lidars[k];
    const LidarResult& c = runs["config"].lidars[k];
    ASSERT_EQ(a.name, c.name);
    const double dr = rotationDistance(a.T_base_lidar, c.T_base_lidar) * 180.0 / M_PI;
    const double dt = translationDistance(a.T_base_lidar, c.T_base_lidar);
    std::printf("  %s: auto result %.4f deg / %.2f mm from the config start's\n", a.name.c_str(), dr, 1e3 * dt);
    EXPECT_LT(dr, 0.02) << a.name;
    EXPECT_LT(dt, 0.002) << a.name;
  }
}

// `initial_extrinsic: auto` on the scan folders alone (no poses.txt: the base trajectory comes
// from the base lidar's own odometry): either the same result as from the config's start, or exit
// 3 with a status that is not `ok` and warnings that say why; never `ok` in another basin.
TEST(MlccScene2, FromAutoWithoutPosesTheResultIsTheConfigsStartsOrExitThreeSaysWhy) {
  ASSERT_TRUE(fs::exists(kData / "config.yaml")) << kData;
  test::TempDir tmp("rigcal_mlcc_scene2_no_poses");
  const fs::path data = tmp.path / "scans";
  fs::create_directories(data);
  for (const char* lidar : {"L0", "L1", "L2"}) fs::create_directory_symlink(kData / lidar, data / lidar);
  std::ofstream(tmp.path / "auto.yaml") << "data: " << data.string()
                                        << "\nbase_lidar: L1\nlidars:\n  L1: {}\n  L0: {initial_extrinsic: auto}\n"
                                           "  L2: {initial_extrinsic: auto}\ncapture: {mode: sweep}\n";
  const int config_code = test::run("calibrate --config " + (kData / "config.yaml").string() + " --out " +
                                        (tmp.path / "config").string(),
                                    (tmp.path / "config.log").string());
  ASSERT_EQ(config_code, 0) << test::slurp((tmp.path / "config.log").string());
  const auto t0 = std::chrono::steady_clock::now();
  const int code = test::run("calibrate --config " + (tmp.path / "auto.yaml").string() + " --out " +
                                 (tmp.path / "auto").string(),
                             (tmp.path / "auto.log").string());
  std::printf("auto without poses: exit %d, %.1f s end to end\n", code,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  const std::string log = test::slurp((tmp.path / "auto.log").string());
  ASSERT_TRUE(code == 0 || code == 3) << log;
  ASSERT_TRUE(fs::exists(tmp.path / "auto" / "results.yaml")) << log;
  const CalibrationResult config = io::readResults((tmp.path / "config" / "results.yaml").string());
  const CalibrationResult automatic = io::readResults((tmp.path / "auto" / "results.yaml").string());
  if (code == 3) {
    EXPECT_NE(automatic.status, CalibrationStatus::kOk) << log;
    EXPECT_FALSE(automatic.warnings.empty()) << log;
    for (const std::string& w : automatic.warnings) std::printf("  warning: %s\n", w.c_str());
    return;
  }
  EXPECT_EQ(automatic.status, config.status);
  ASSERT_EQ(automatic.lidars.size(), config.lidars.size());
  for (std::size_t k = 0; k < config.lidars.size(); ++k) {
    const LidarResult& a = automatic.lidars[k];
    const LidarResult& c = config.lidars[k];
    ASSERT_EQ(a.name, c.name);
    EXPECT_LT(rotationDistance(a.T_base_lidar, c.T_base_lidar) * 180.0 / M_PI, 0.02) << a.name;
    EXPECT_LT(translationDistance(a.T_base_lidar, c.T_base_lidar), 0.002) << a.name;
  }
}

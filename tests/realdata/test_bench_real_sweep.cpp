// ctest-labels: slow
// `rigcal bench --suite pipeline --json --real-sweep ../shared/data/mlcc-scene2` through the binary:
// the real sweep calibrated from its config's start and from `auto` in one process, each with its
// time per stage and peak resident memory (docs/benchmarks-suites.md "Real sweep").
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>

#include "support/cli.h"

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

const fs::path kData = fs::path(RIGCAL_SHARED_DATA_DIR) / "mlcc-scene2";

// One suite run for every test of this file (it takes minutes).
const json& suite() {
  static const json j = [] {
    const rigcal::test::CapturedRun r =
        rigcal::test::runCapture("bench --suite pipeline --json --real-sweep " + kData.string());
    EXPECT_EQ(r.exit_code, 0) << r.out;
    json parsed = json::parse(r.out, nullptr, false);
    return parsed.is_discarded() ? json::object() : parsed;
  }();
  return j;
}

std::vector<std::string> stageNames(const json& run) {
  std::vector<std::string> names;
  for (const auto& st : run.value("stages", json::array())) names.push_back(st.value("name", ""));
  return names;
}

}  // namespace

// Both runs report their stages, peak memory under the 1 GB, and the same status; the
// automatic guess lands in the config start's basin (0.02 deg / 2 mm, as
// MlccScene2.FromAutoWithItsPosesTheResultIsTheConfigsStarts) and takes at most 2x the CPU of the
// run from the config's start (each the least of the suite's alternating repetitions). One test,
// so the suite runs once.
TEST(BenchRealSweep, BothRunsReportTheirStagesAndMemoryAndAutoReachesTheSameResultInAtMostTwiceTheTime) {
  ASSERT_TRUE(fs::exists(kData / "config.yaml")) << kData;
  const json& j = suite();
  ASSERT_TRUE(j.contains("real_sweep")) << j.dump(2);
  const json& rs = j["real_sweep"];
  ASSERT_EQ(rs["runs"].size(), 2u);
  const json& config = rs["runs"][0];
  const json& automatic = rs["runs"][1];
  EXPECT_EQ(config["name"], "config start");
  EXPECT_EQ(automatic["name"], "auto");
  for (const json* run : {&config, &automatic}) {
    const std::vector<std::string> names = stageNames(*run);
    ASSERT_FALSE(names.empty());
    EXPECT_EQ(names.front(), "read");
    const double peak = (*run)["peak_rss_bytes"].get<double>();
    std::printf("%s: %.1f s CPU, %.1f s wall, peak RSS %.0f MB, %s\n", (*run)["name"].get<std::string>().c_str(),
                (*run)["time"]["cpu_s"].get<double>(), (*run)["time"]["wall_s"].get<double>(), peak / 1e6,
                (*run)["status"].get<std::string>().c_str());
    EXPECT_GT(peak, 0.0);
    EXPECT_LT(peak, 1e9);
  }
  EXPECT_EQ(automatic["status"], config["status"]);
  const std::vector<std::string> auto_stages = stageNames(automatic);
  for (const char* part : {"initial extrinsics / odometry", "initial extrinsics / candidate scoring"})
    EXPECT_NE(std::find(auto_stages.begin(), auto_stages.end(), part), auto_stages.end()) << part;
  ASSERT_EQ(rs["auto_vs_config"].size(), 2u);
  for (const auto& [lidar, e] : rs["auto_vs_config"].items()) {
    std::printf("  %s: auto %.4f deg / %.2f mm from the config start's\n", lidar.c_str(), e["deg"].get<double>(),
                1e3 * e["m"].get<double>());
    EXPECT_LT(e["deg"].get<double>(), 0.02) << lidar;
    EXPECT_LT(e["m"].get<double>(), 0.002) << lidar;
  }
  EXPECT_GE(rs["repetitions"].get<int>(), 2);
  const double ratio = rs["cpu_ratio_auto_to_config"].get<double>();
  std::printf("auto / config start CPU: %.2f\n", ratio);
  EXPECT_LE(ratio, 2.0);
}

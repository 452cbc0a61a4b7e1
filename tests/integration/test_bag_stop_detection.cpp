// ctest-labels: slow
// Stop detection end to end: the sample_data sweep (car-roof-4, room, 24 stops of 15 deg, +-2 deg
// wobble, seed 2024, initial extrinsics 3 deg / 0.1 m off) recorded as ONE continuous recording
// (`rigcal simulate --record-between-stops`: the lidars keep scanning while the turntable moves, the
// moving scans motion-distorted) and calibrated through `rigcal calibrate` with
// keyframes.stop_detection from the base lidar's own motion (no poses given). Every true stop is
// found once (each keyframe lies in a distinct still window of ground_truth.yaml, and there is one
// per window) and every extrinsic meets the sample_data bounds (0.05 deg / 5 mm of the truth, NEES
// below the 99% chi-square bound). Integrating every still scan of each stop finds the same stops
// and meets the accuracy bounds. The same recording written as MCAP by the Python `mcap` writer
// (tests/fixtures/sweep_to_bags.py) calibrates bit for bit like the sweep directory.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "rigcal/io/results_io.h"
#include "rigcal/sim/rig_yaml.h"
#include "support/cli.h"

namespace fs = std::filesystem;
using namespace rigcal;
using rigcal::test::run;
using rigcal::test::slurp;

namespace {

constexpr double kChi2_99_6dof = 16.812;

struct Recording {
  fs::path dir;
  std::string error;
  int rc = -1;
  Recording() {
    dir = fs::temp_directory_path() / ("rigcal_stop_detection_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    const std::string sim = "simulate --rig car-roof-4 --scene room --mode stop-and-go --record-between-stops "
                            "--stops 24 --wobble-deg 2 --seed 2024 --init-error-deg 3 --init-error-m 0.1 --out " +
                            dir.string();
    if (run(sim, dir.string() + ".simulate.log") != 0) {
      error = "simulate failed: " + slurp(dir.string() + ".simulate.log");
      return;
    }
    rc = run("calibrate --config " + (dir / "config.yaml").string() + " --threads 2 --out " + (dir / "out").string(),
             (dir / "calibrate.log").string());
  }
  ~Recording() {
    fs::remove_all(dir);
    fs::remove(dir.string() + ".simulate.log");
  }
};

Recording& recording() {
  static Recording r;
  return r;
}

}  // namespace

namespace {

// Every true stop found once: one keyframe per still window of ground_truth.yaml, inside it.
void expectEveryStop(const fs::path& dir, const CalibrationResult& res, const std::string& log) {
  EXPECT_NE(log.find("stop detection (lidar): 24 stops"), std::string::npos) << log;
  const YAML::Node gt = YAML::LoadFile((dir / "ground_truth.yaml").string());
  std::vector<std::pair<std::int64_t, std::int64_t>> windows;
  for (const auto& s : gt["stops"]) windows.push_back({s["still_from_ns"].as<std::int64_t>(), s["still_to_ns"].as<std::int64_t>()});
  ASSERT_EQ(windows.size(), 24u);
  // The recording holds the moving scans too: many more scans than stops.
  EXPECT_GT(gt["lidars"]["top"]["scans"].as<int>(), 200);
  ASSERT_EQ(res.keyframe_stamps_ns.size(), windows.size());
  for (std::size_t j = 0; j < windows.size(); ++j) {
    EXPECT_GE(res.keyframe_stamps_ns[j], windows[j].first) << "keyframe " << j;
    EXPECT_LT(res.keyframe_stamps_ns[j], windows[j].second) << "keyframe " << j;
  }
}

// The sample_data bounds (test_calibrate_sample.cpp): 0.05 deg / 5 mm of the truth and, with
// check_nees, NEES below the 99% chi-square bound of the reported covariance.
void expectSampleBounds(const fs::path& dir, const CalibrationResult& res, bool check_nees) {
  EXPECT_EQ(res.status, CalibrationStatus::kOk);
  const auto truth = sim::readGroundTruthExtrinsics((dir / "ground_truth.yaml").string());
  for (const auto& l : res.lidars) {
    if (l.name == res.base_lidar) continue;
    const SE3& T = truth.at(l.name);
    const double rot_deg = rotationDistance(l.T_base_lidar, T) * 180.0 / M_PI;
    const double trans_m = translationDistance(l.T_base_lidar, T);
    const Vec6 d = boxminus(T, l.T_base_lidar);  // T_true = T_est [+] d
    const double nees = d.dot(l.covariance.ldlt().solve(d));
    std::printf("%-6s error %.4f deg %.2f mm, NEES %.2f\n", l.name.c_str(), rot_deg, trans_m * 1e3, nees);
    EXPECT_LT(rot_deg, 0.05) << l.name;
    EXPECT_LT(trans_m, 0.005) << l.name;
    if (check_nees) {
      EXPECT_LT(nees, kChi2_99_6dof) << l.name;
    }
  }
}

}  // namespace

TEST(StopDetectionCalibrate, FindsEveryStopAndMeetsTheSampleDataBounds) {
  Recording& r = recording();
  ASSERT_TRUE(r.error.empty()) << r.error;
  ASSERT_EQ(r.rc, 0) << slurp((r.dir / "calibrate.log").string());
  const CalibrationResult res = io::readResults((r.dir / "out" / "results.yaml").string());
  expectEveryStop(r.dir, res, slurp((r.dir / "calibrate.log").string()));
  expectSampleBounds(r.dir, res, true);
}

// Integrating every still scan of a stop (max_scans: 0): the same stops and the accuracy bounds;
// the NEES is printed, not bounded (the covariance counts repeated scans of one pose as
// independent; docs/input-formats.md "Stop detection").
TEST(StopDetectionCalibrate, IntegratingEveryStillScanMeetsTheAccuracyBounds) {
  Recording& r = recording();
  ASSERT_TRUE(r.error.empty()) << r.error;
  std::string config = slurp((r.dir / "config.yaml").string());
  const std::string key = "stop_detection: {enabled: true}";
  const auto at = config.find(key);
  ASSERT_NE(at, std::string::npos) << config;
  config.replace(at, key.size(), "stop_detection: {enabled: true, max_scans: 0}");
  const fs::path cfg = r.dir / "config_all.yaml";
  std::ofstream(cfg) << config;
  const std::string log = (r.dir / "all.log").string();
  ASSERT_EQ(run("calibrate --config " + cfg.string() + " --threads 2 --out " + (r.dir / "out_all").string(), log), 0)
      << slurp(log);
  const CalibrationResult res = io::readResults((r.dir / "out_all" / "results.yaml").string());
  expectEveryStop(r.dir, res, slurp(log));
  EXPECT_NE(slurp(log).find("top 4-9"), std::string::npos) << slurp(log);  // 4 still scans, the last stop 9
  expectSampleBounds(r.dir, res, false);
}

TEST(StopDetectionCalibrate, TheRecordingAsMcapCalibratesLikeTheSweepDirectory) {
  Recording& r = recording();
  ASSERT_TRUE(r.error.empty()) << r.error;
  ASSERT_EQ(r.rc, 0) << slurp((r.dir / "calibrate.log").string());
  const fs::path bags = r.dir / "bags";
  const std::string log = (r.dir / "bags.log").string();
  const std::string cmd = std::string(RIGCAL_PYTHON) + " " + RIGCAL_SOURCE_DIR + "/tests/fixtures/sweep_to_bags.py " +
                          (r.dir / "config.yaml").string() + " " + bags.string() + " --only zstd > " + log + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "sweep_to_bags.py (scripts/install-test-deps.sh installs its packages):\n"
                                         << slurp(log);
  const fs::path out = r.dir / "out_mcap";
  ASSERT_EQ(run("calibrate --config " + (bags / "config_zstd.yaml").string() + " --threads 2 --out " + out.string(),
                (r.dir / "mcap.log").string()),
            0)
      << slurp((r.dir / "mcap.log").string());
  EXPECT_NE(slurp((r.dir / "mcap.log").string()).find("stop detection (lidar): 24 stops"), std::string::npos);
  EXPECT_EQ(rigcal::test::comparableResults(slurp((out / "results.yaml").string())),
            rigcal::test::comparableResults(slurp((r.dir / "out" / "results.yaml").string())));
}

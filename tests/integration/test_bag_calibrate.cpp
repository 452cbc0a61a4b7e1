// A capture read from ROS bags calibrates to the same result as the sweep directory it came from,
// bit for bit: a simulated sweep (8 stops, 4 lidars, poses.txt) written by independent Python writers
// (tests/fixtures/sweep_to_bags.py: MCAP zstd / lz4 / uncompressed without summary / ROS 1 encoded,
// rosbag2 SQLite, ROS 1 bags plain / bz2 / lz4) and calibrated through `data:` + `topic:`;
// results.yaml equals the sweep directory's apart from run times and the recorded input paths.
// Also `rigcal extract` of a bag writes a sweep directory that calibrates the same again.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli.h"
#include "support/sim_capture.h"

namespace fs = std::filesystem;
using rigcal::test::run;
using rigcal::test::slurp;

namespace {

struct BagCapture {
  fs::path dir;
  std::string error;
  std::vector<std::string> bags;
  std::string reference;  // comparable results.yaml of the sweep directory

  BagCapture() {
    const std::string capture =
        rigcal::test::cachedCapture("bag_calibrate_room", "--scene room --stops 8 --sweep-angle-deg 140 --seed 5", &error);
    if (!error.empty()) return;
    dir = fs::temp_directory_path() / ("rigcal_bag_calibrate_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    const std::string log = (dir / "bags.log").string();
    const std::string cmd = std::string(RIGCAL_PYTHON) + " " + RIGCAL_SOURCE_DIR + "/tests/fixtures/sweep_to_bags.py " +
                            capture + "/config.yaml " + dir.string() + " > " + log + " 2>&1";
    if (std::system(cmd.c_str()) != 0) {
      error = "sweep_to_bags.py failed (scripts/install-test-deps.sh installs its packages):\n" + slurp(log);
      return;
    }
    std::istringstream names(slurp(log));
    for (std::string n; names >> n;) bags.push_back(n);
    if (run("calibrate --config " + capture + "/config.yaml --threads 2 --quiet --out " + (dir / "sweep_out").string(),
            (dir / "sweep.log").string()) != 0)
      error = "calibrate on the sweep directory failed:\n" + slurp((dir / "sweep.log").string());
    reference = rigcal::test::comparableResults(slurp((dir / "sweep_out" / "results.yaml").string()));
  }
  ~BagCapture() { fs::remove_all(dir); }
};

BagCapture& fixture() {
  static BagCapture c;
  return c;
}

}  // namespace

TEST(BagCalibrate, EveryContainerCalibratesBitForBitLikeTheSweepDirectory) {
  BagCapture& c = fixture();
  ASSERT_TRUE(c.error.empty()) << c.error;
  ASSERT_EQ(c.bags.size(), 8u);
  ASSERT_NE(c.reference.find("status:"), std::string::npos);
  for (const auto& name : c.bags) {
    const fs::path out = c.dir / ("out_" + name);
    const std::string log = (c.dir / ("calibrate_" + name + ".log")).string();
    ASSERT_EQ(run("calibrate --config " + (c.dir / ("config_" + name + ".yaml")).string() + " --threads 2 --out " +
                      out.string(), log), 0) << name << "\n" << slurp(log);
    EXPECT_EQ(rigcal::test::comparableResults(slurp((out / "results.yaml").string())), c.reference) << name;
  }
}

TEST(BagCalibrate, ExtractWritesTheSweepThatCalibratesTheSame) {
  BagCapture& c = fixture();
  ASSERT_TRUE(c.error.empty()) << c.error;
  const fs::path sweep = c.dir / "extracted";
  const std::string log = (c.dir / "extract.log").string();
  ASSERT_EQ(run("extract --config " + (c.dir / "config_zstd.yaml").string() + " --out " + sweep.string(), log), 0)
      << slurp(log);
  EXPECT_TRUE(fs::exists(sweep / "poses.txt"));
  // The same config, pointed at the extracted folder (no topics).
  std::string config = slurp((c.dir / "config_zstd.yaml").string());
  std::istringstream in(config);
  std::string line, text = "data: " + sweep.string() + "\n";
  while (std::getline(in, line))
    if (line.rfind("data:", 0) != 0 && line.rfind("poses:", 0) != 0 && line.find("topic:") == std::string::npos)
      text += line + "\n";
  const fs::path cfg = c.dir / "config_extracted.yaml";
  std::ofstream(cfg) << text;
  const fs::path out = c.dir / "out_extracted";
  ASSERT_EQ(run("calibrate --config " + cfg.string() + " --threads 2 --quiet --out " + out.string(), log), 0) << slurp(log);
  EXPECT_EQ(rigcal::test::comparableResults(slurp((out / "results.yaml").string())), c.reference);
}

TEST(BagCalibrate, MissingTopicIsANamedErrorBeforeAnythingIsWritten) {
  BagCapture& c = fixture();
  ASSERT_TRUE(c.error.empty()) << c.error;
  std::string config = slurp((c.dir / "config_zstd.yaml").string());
  const auto at = config.find("/left/points");
  ASSERT_NE(at, std::string::npos);
  config.replace(at, 12, "/left/pointz");
  const fs::path cfg = c.dir / "config_missing_topic.yaml";
  std::ofstream(cfg) << config;
  const fs::path out = c.dir / "out_missing_topic";
  const std::string log = (c.dir / "missing.log").string();
  EXPECT_EQ(run("calibrate --config " + cfg.string() + " --out " + out.string(), log), 2) << slurp(log);
  EXPECT_NE(slurp(log).find("/left/pointz"), std::string::npos) << slurp(log);
  EXPECT_NE(slurp(log).find("capture_zstd.mcap"), std::string::npos) << slurp(log);
  EXPECT_FALSE(fs::exists(out));
}

// rigcal calibrate on sample_data (car-roof-4, initial extrinsics ~3 deg / 0.1 m off, as shipped):
// through the real binary, every extrinsic within 0.05 deg / 5 mm of ground_truth.yaml and within
// the 99% chi-square bound (6 dof) of its reported covariance; status ok, exit 0; the results
// files parse with a YAML and a JSON library; a failing later run leaves the earlier OUT alone.
#include <gtest/gtest.h>

#include "support/cli.h"

#include <nlohmann/json.hpp>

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

namespace {

const std::string kSample = std::string(RIGCAL_SOURCE_DIR) + "/sample_data";
constexpr double kChi2_99_6dof = 16.812;


}  // namespace

class CalibrateSample : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    out_ = (fs::temp_directory_path() / ("rigcal_sample_" + std::to_string(::getpid()))).string();
    rc_ = run("calibrate --config " + kSample + "/config.yaml --out " + out_ + " --threads 2",
              out_ + ".log");
  }
  static void TearDownTestSuite() {
    fs::remove_all(out_);
    fs::remove(out_ + ".log");
  }
  static std::string out_;
  static int rc_;
};
std::string CalibrateSample::out_;
int CalibrateSample::rc_ = -1;

TEST_F(CalibrateSample, ExitsZeroWithStatusOk) {
  ASSERT_EQ(rc_, 0) << slurp(out_ + ".log");
  const CalibrationResult r = io::readResults(out_ + "/results.yaml");
  EXPECT_EQ(r.status, CalibrationStatus::kOk);
  for (const char* f : {"results.yaml", "results.json", "poses.txt", "report.html", "report.txt",
                        "merged_before.pcd", "merged_after.pcd", "lidars.urdf",
                        "static_transforms.launch.py", "sensor_kit_calibration.yaml"})
    EXPECT_TRUE(fs::exists(out_ + "/" + f)) << f;
}

TEST_F(CalibrateSample, ExtrinsicsWithinBoundsOfGroundTruthAndCovariance) {
  ASSERT_EQ(rc_, 0) << slurp(out_ + ".log");
  const CalibrationResult r = io::readResults(out_ + "/results.yaml");
  const auto truth = sim::readGroundTruthExtrinsics(kSample + "/ground_truth.yaml");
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
    EXPECT_LT(nees, kChi2_99_6dof) << l.name << ": error " << rot_deg << " deg " << trans_m * 1e3
                                   << " mm, NEES " << nees;
    std::printf("%-6s error %.4f deg %.2f mm, NEES %.2f\n", l.name.c_str(), rot_deg, trans_m * 1e3, nees);
  }
}

TEST_F(CalibrateSample, ResultsJsonMatchesYaml) {
  ASSERT_EQ(rc_, 0);
  const nlohmann::json j = nlohmann::json::parse(slurp(out_ + "/results.json"));
  const CalibrationResult r = io::readResults(out_ + "/results.yaml");
  EXPECT_EQ(j.at("status"), "ok");
  EXPECT_EQ(j.at("base_lidar"), r.base_lidar);
  for (const auto& l : r.lidars) {
    const auto& t = j.at("lidars").at(l.name).at("translation_m");
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(t[i].get<double>(), l.T_base_lidar.translation()(i), 1e-9);
    EXPECT_EQ(j.at("lidars").at(l.name).at("covariance").size(), 6u);
  }
}

TEST_F(CalibrateSample, FailingRunLeavesEarlierOutputUntouched) {
  ASSERT_EQ(rc_, 0);
  const std::string before = slurp(out_ + "/results.yaml");
  // A config with a misspelt key: exit 1 naming the key, OUT unchanged.
  const std::string bad = out_ + "_bad.yaml";
  {
    std::ofstream f(bad);
    f << "data: " << kSample << "/sweep\nbase_lidar: top\nlidars:\n  top: {}\n  left:\n"
      << "    initial_extrinsc: {translation_m: [0, 0, 0], rpy_deg: [0, 0, 0]}\n";
  }
  EXPECT_EQ(run("calibrate --config " + bad + " --out " + out_, out_ + "_bad.log"), 1);
  EXPECT_NE(slurp(out_ + "_bad.log").find("initial_extrinsc"), std::string::npos) << slurp(out_ + "_bad.log");
  EXPECT_EQ(slurp(out_ + "/results.yaml"), before);
  fs::remove(bad);
  fs::remove(out_ + "_bad.log");
}

TEST_F(CalibrateSample, ReportCommandRebuildsTheReport) {
  ASSERT_EQ(rc_, 0);
  const std::string copy = out_ + "_copy";
  fs::remove_all(copy);
  fs::copy(out_, copy);
  fs::remove(copy + "/report.html");
  fs::remove(copy + "/report.txt");
  EXPECT_EQ(run("report " + copy, copy + ".log"), 0) << slurp(copy + ".log");
  EXPECT_EQ(slurp(copy + "/report.txt"), slurp(out_ + "/report.txt"));
  EXPECT_NE(slurp(copy + "/report.html").find("data:image/png;base64,"), std::string::npos);
  fs::remove_all(copy);
  fs::remove(copy + ".log");
}

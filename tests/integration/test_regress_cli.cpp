// `rigcal regress` end to end: results files written by the results writer (io/results_io.h), the
// binary run on them; exit codes 0 / 4 / 1 / 2, only the moved lidar named, --json parses.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "rigcal/core/calibration_result.h"
#include "rigcal/core/se3.h"
#include "rigcal/io/results_io.h"

using namespace rigcal;
namespace fs = std::filesystem;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct CliRun {
  int exit_code = -1;
  std::string out;  // stdout and stderr
};

CliRun run(const std::string& args) {
  const std::string cmd = std::string(RIGCAL_BINARY) + " regress " + args + " 2>&1";
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  for (std::size_t n; (n = fread(buf.data(), 1, buf.size(), p)) > 0;) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

CliRun runJson(const std::string& args, nlohmann::json* j) {
  const std::string cmd = std::string(RIGCAL_BINARY) + " regress " + args + " --json";
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");  // stdout only: it must be JSON and nothing else
  if (!p) return r;
  std::array<char, 4096> buf;
  for (std::size_t n; (n = fread(buf.data(), 1, buf.size(), p)) > 0;) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  *j = nlohmann::json::parse(r.out);
  return r;
}

CalibrationResult rig() {
  CalibrationResult r;
  r.base_lidar = "top";
  const char* names[] = {"top", "front", "left", "right"};
  const Vec3 t[] = {Vec3::Zero(), Vec3(1.2, 0.0, -0.4), Vec3(0.1, 0.7, -0.3), Vec3(0.1, -0.7, -0.3)};
  const Vec3 rpy_deg[] = {Vec3::Zero(), Vec3(0, 5, 0), Vec3(0, 0, 90), Vec3(2, 0, -90)};
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 4; ++k) {
    LidarResult l;
    l.name = names[k];
    l.T_base_lidar = makeSE3(rotationFromRpy(rpy_deg[k] * kDeg), t[k]);
    l.T_base_lidar_initial = l.T_base_lidar;
    if (k > 0) {  // a full SPD covariance of about 0.01 deg / 1 mm
      Mat6 A;
      for (int i = 0; i < 36; ++i) A(i / 6, i % 6) = 0.3 * n(rng);
      Vec6 s;
      s << Vec3::Constant(0.01 * kDeg), Vec3::Constant(0.001);
      l.covariance = s.asDiagonal() * (A * A.transpose() / 6.0 + Mat6::Identity()) * s.asDiagonal();
    }
    l.observability.description = "well constrained";
    l.features = 200;
    l.scans = 10;
    r.lidars.push_back(l);
  }
  return r;
}

class RegressCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("rigcal_test_regress_cli_" + std::to_string(std::random_device{}()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Writes OUT/results.yaml (and .json) with the results writer; returns the yaml path.
  std::string write(const std::string& name, const CalibrationResult& r) {
    const fs::path out = dir_ / name;
    fs::create_directories(out);
    io::writeResultFiles(r, out.string());
    return (out / "results.yaml").string();
  }
  std::string file(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }

  fs::path dir_;
};

LidarResult& lidar(CalibrationResult& r, const std::string& name) {
  for (auto& l : r.lidars)
    if (l.name == name) return l;
  return r.lidars.front();
}

}  // namespace

TEST_F(RegressCli, SameResultsExitZero) {
  const CalibrationResult a = rig();
  const std::string pa = write("A", a), pb = write("B", a);
  const CliRun r = run("--baseline " + pa + " --candidate " + pb);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("all 4 lidars within"), std::string::npos) << r.out;
  // A results folder stands for its results.yaml.
  EXPECT_EQ(run("--baseline " + (dir_ / "A").string() + " --candidate " + (dir_ / "B").string()).exit_code, 0);
}

TEST_F(RegressCli, RotatedMountExitsFourNamingOnlyThatLidar) {
  const CalibrationResult a = rig();
  CalibrationResult b = a;
  LidarResult& left = lidar(b, "left");
  left.T_base_lidar.linear() = expSO3(0.3 * kDeg * Vec3(0, 0, 1)) * left.T_base_lidar.linear();
  const std::string pa = write("A", a), pb = write("B", b);

  const CliRun r = run("--baseline " + pa + " --candidate " + pb);
  EXPECT_EQ(r.exit_code, 4) << r.out;
  EXPECT_NE(r.out.find("1 of 4 lidars moved: left\n"), std::string::npos) << r.out;

  nlohmann::json j;
  const CliRun rj = runJson("--baseline " + pa + " --candidate " + pb, &j);
  EXPECT_EQ(rj.exit_code, 4);
  EXPECT_EQ(j["moved"], nlohmann::json::array({"left"}));
  EXPECT_EQ(j["moved_count"], 1);
  ASSERT_EQ(j["lidars"].size(), 4u);
  for (const auto& l : j["lidars"]) {
    EXPECT_EQ(l["moved"].get<bool>(), l["name"] == "left") << l.dump();
    if (l["name"] == "left") {
      EXPECT_NEAR(l["rotation_deg"].get<double>(), 0.3, 1e-9);
      EXPECT_TRUE(l["exceeds"]["rotation"].get<bool>());
    }
  }
  EXPECT_TRUE(j["lidars"][0]["mahalanobis"].is_null());  // the base lidar has no covariance

  // Loosened past the move (and the sigma test off), the same pair is within.
  EXPECT_EQ(run("--baseline " + pa + " --candidate " + pb + " --rot-tol-deg 0.5 --sigma 0").exit_code, 0);
}

TEST_F(RegressCli, ShiftedMountExitsFourNamingOnlyThatLidar) {
  const CalibrationResult a = rig();
  CalibrationResult b = a;
  lidar(b, "right").T_base_lidar.translation() += Vec3(0.0, 0.01, 0.0);
  const std::string pa = write("A", a), pb = write("B", b);
  nlohmann::json j;
  const CliRun r = runJson("--baseline " + pa + " --candidate " + pb, &j);
  EXPECT_EQ(r.exit_code, 4) << r.out;
  EXPECT_EQ(j["moved"], nlohmann::json::array({"right"}));
  for (const auto& l : j["lidars"])
    if (l["name"] == "right") {
      EXPECT_NEAR(l["translation_m"].get<double>(), 0.01, 1e-12);
      EXPECT_TRUE(l["exceeds"]["translation"].get<bool>());
      EXPECT_FALSE(l["exceeds"]["rotation"].get<bool>());
    }
  EXPECT_EQ(run("--baseline " + pa + " --candidate " + pb + " --trans-tol-m 0.02 --sigma 0").exit_code, 0);
}

TEST_F(RegressCli, RemovedLidarIsReportedAndCountsAsMoved) {
  const CalibrationResult a = rig();
  CalibrationResult b = a;
  b.lidars.pop_back();  // "right" gone
  const CliRun r = run("--baseline " + write("A", a) + " --candidate " + write("B", b));
  EXPECT_EQ(r.exit_code, 4) << r.out;
  EXPECT_NE(r.out.find("only in the baseline"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("lidars moved: right\n"), std::string::npos) << r.out;
}

TEST_F(RegressCli, BadInputsExitTwoNamingTheFile) {
  const std::string pa = write("A", rig());
  const std::string missing = (dir_ / "nowhere" / "results.yaml").string();
  CliRun r = run("--baseline " + pa + " --candidate " + missing);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find(missing), std::string::npos) << r.out;

  const std::string garbage = file("garbage.yaml", "rigcal_version: [unclosed\n");
  r = run("--baseline " + garbage + " --candidate " + pa);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find(garbage), std::string::npos) << r.out;

  const std::string no_lidars = file("no_lidars.yaml", "rigcal_version: \"0.1.0\"\nstatus: ok\n");
  r = run("--baseline " + pa + " --candidate " + no_lidars);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find(no_lidars), std::string::npos) << r.out;

  CalibrationResult other = rig();
  other.base_lidar = "front";
  r = run("--baseline " + pa + " --candidate " + write("C", other));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("base_lidar differs"), std::string::npos) << r.out;
}

TEST_F(RegressCli, UsageErrorsExitOne) {
  const std::string pa = write("A", rig());
  EXPECT_EQ(run("--baseline " + pa).exit_code, 1);  // no --candidate
  EXPECT_EQ(run("--baseline " + pa + " --candidate " + pa + " --sigma -1").exit_code, 1);
  EXPECT_EQ(run("--baseline " + pa + " --candidate " + pa + " --rot-tol-deg abc").exit_code, 1);
  EXPECT_EQ(run("--baseline " + pa + " --candidate " + pa + " --bogus").exit_code, 1);
}

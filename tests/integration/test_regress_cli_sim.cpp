// ctest-labels: slow
// `rigcal regress` on real calibrations of simulated captures: the
// committed car-roof-4 sample calibrated twice (same data, same threads) is within (exit 0); the
// same capture simulated with the left mount turned 0.3 deg, or the right mount shifted 1 cm,
// calibrated and compared against the sample's calibration exits 4 naming that lidar only.
// About 40 s on an idle machine (two simulations of 24 stops and four calibrations).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>

namespace fs = std::filesystem;

namespace {

struct CliRun {
  int exit_code = -1;
  std::string out;
};

CliRun run(const std::string& args, bool merge_stderr = true) {
  const std::string cmd = std::string(RIGCAL_BINARY) + " " + args + (merge_stderr ? " 2>&1" : " 2>/dev/null");
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  for (std::size_t n; (n = fread(buf.data(), 1, buf.size(), p)) > 0;) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The sample's simulate command (sample_data/README.md) on another rig file.
const char* kSimulateArgs =
    " --scene room --mode stop-and-go --stops 24 --wobble-deg 2 --seed 2024 --init-error-deg 3"
    " --init-error-m 0.1 --threads 2 --force";

class RegressSim : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("rigcal_test_regress_sim_" + std::to_string(std::random_device{}()));
    fs::create_directories(dir_);
    const std::string config = std::string(RIGCAL_SOURCE_DIR) + "/sample_data/config.yaml";
    baseline_ = calibrate(config, "baseline");
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static std::string calibrate(const std::string& config, const std::string& name) {
    const fs::path out = dir_ / name;
    const CliRun r = run("calibrate --config " + config + " --out " + out.string() + " --threads 2 --quiet");
    EXPECT_EQ(r.exit_code, 0) << r.out;
    return (out / "results.yaml").string();
  }

  // Simulates the sample capture with `from` replaced by `to` in the car-roof-4 rig file and
  // calibrates it; returns its results.yaml.
  static std::string perturbedCalibration(const std::string& name, const std::string& from, const std::string& to) {
    std::string rig = readText(fs::path(RIGCAL_SOURCE_DIR) / "configs" / "rigs" / "car-roof-4.yaml");
    const auto at = rig.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at == std::string::npos) return {};
    rig.replace(at, from.size(), to);
    const fs::path rig_file = dir_ / (name + "_rig.yaml");
    std::ofstream(rig_file) << rig;
    const fs::path sim = dir_ / (name + "_sim");
    const CliRun s = run("simulate --rig " + rig_file.string() + " --out " + sim.string() + kSimulateArgs);
    EXPECT_EQ(s.exit_code, 0) << s.out;
    return calibrate((sim / "config.yaml").string(), name);
  }

  static nlohmann::json regress(const std::string& candidate, int* exit_code) {
    const CliRun r = run("regress --baseline " + baseline_ + " --candidate " + candidate + " --json", false);
    *exit_code = r.exit_code;
    return nlohmann::json::parse(r.out);
  }

  static fs::path dir_;
  static std::string baseline_;
};

fs::path RegressSim::dir_;
std::string RegressSim::baseline_;

}  // namespace

TEST_F(RegressSim, RecalibratingTheSameDataIsWithin) {
  const std::string again = calibrate(std::string(RIGCAL_SOURCE_DIR) + "/sample_data/config.yaml", "again");
  int code = -1;
  const nlohmann::json j = regress(again, &code);
  EXPECT_EQ(code, 0) << j.dump(2);
  EXPECT_TRUE(j["moved"].empty());
  // Same input, same threads: the same extrinsics (R_c R_b^T of the same R leaves ~1e-16 rad of
  // rounding in the angle; translations compare exactly).
  for (const auto& l : j["lidars"]) {
    EXPECT_LT(l["rotation_deg"].get<double>(), 1e-12) << l.dump();
    EXPECT_EQ(l["translation_m"].get<double>(), 0.0) << l.dump();
  }
}

TEST_F(RegressSim, LeftMountTurnedPointThreeDegreesIsTheOnlyMove) {
  const std::string candidate = perturbedCalibration(
      "left_rot", "rpy_deg: [1.5, 32.0, 88.0]", "rpy_deg: [1.5, 32.0, 88.3]");
  int code = -1;
  const nlohmann::json j = regress(candidate, &code);
  EXPECT_EQ(code, 4) << j.dump(2);
  EXPECT_EQ(j["moved"], nlohmann::json::array({"left"})) << j.dump(2);
  for (const auto& l : j["lidars"])
    if (l["name"] == "left") {
      EXPECT_NEAR(l["rotation_deg"].get<double>(), 0.3, 0.05) << l.dump();
    }
}

TEST_F(RegressSim, RightMountShiftedOneCentimetreIsTheOnlyMove) {
  const std::string candidate = perturbedCalibration(
      "right_shift", "translation_m: [0.20, -0.80, -0.30]", "translation_m: [0.21, -0.80, -0.30]");
  int code = -1;
  const nlohmann::json j = regress(candidate, &code);
  EXPECT_EQ(code, 4) << j.dump(2);
  EXPECT_EQ(j["moved"], nlohmann::json::array({"right"})) << j.dump(2);
  for (const auto& l : j["lidars"])
    if (l["name"] == "right") {
      EXPECT_NEAR(l["translation_m"].get<double>(), 0.01, 0.003) << l.dump();
    }
}

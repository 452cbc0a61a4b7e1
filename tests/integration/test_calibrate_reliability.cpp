// `rigcal calibrate` through the binary on a small simulated capture (8 stops, poses.txt given):
// the nightly regression (`--baseline`, exit 0 / 4 / 3 and their precedence), determinism (same
// input and threads: bit-identical results files but for quality.runtime_s; 1 vs 2 threads within
// 1e-9), and Ctrl-C (exit 130, no OUT, no temporary folder, an earlier OUT untouched).
// docs/reliability.md.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <thread>

#include "rigcal/io/results_io.h"
#include "support/cli.h"
#include "support/sim_capture.h"

namespace fs = std::filesystem;
using namespace rigcal;
using rigcal::test::run;
using rigcal::test::slurp;

namespace {

const char* kSimulate = "--scene room --stops 8 --sweep-angle-deg 140 --seed 5";

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// The room capture, the same with the left mount turned 0.3 deg, and the field capture; calibrated
// once per process where a test needs it.
class CalibrateReliability : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir("rigcal_calibrate_reliability");
    std::string error;
    room_ = test::cachedCapture("reliability_room", kSimulate, &error);
    ASSERT_TRUE(error.empty()) << error;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }

  static fs::path dir() { return dir_->path; }
  static std::string config() { return room_ + "/config.yaml"; }

  // Runs calibrate; returns the exit code, the log in *log.
  static int calibrate(const std::string& config_path, const std::string& out, const std::string& extra,
                       std::string* log) {
    const std::string log_path = out + ".log";
    const int code = run("calibrate --config " + config_path + " --out " + out + " " + extra, log_path);
    *log = slurp(log_path);
    return code;
  }

  // The baseline: the room capture calibrated with 2 threads (once per process).
  static std::string baseline() {
    static std::string path;
    if (path.empty()) {
      std::string log;
      const std::string out = (dir() / "baseline").string();
      EXPECT_EQ(calibrate(config(), out, "--threads 2", &log), 0) << log;
      path = out + "/results.yaml";
    }
    return path;
  }

  // The room capture simulated with `from` replaced by `to` in the car-roof-4 rig file.
  static std::string perturbedCapture(const std::string& name, const std::string& from, const std::string& to) {
    std::string rig = readText(fs::path(RIGCAL_SOURCE_DIR) / "configs" / "rigs" / "car-roof-4.yaml");
    const auto at = rig.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    rig.replace(at, from.size(), to);
    const fs::path rig_file = dir() / (name + "_rig.yaml");
    std::ofstream(rig_file) << rig;
    const fs::path sim = dir() / name;
    const std::string log = sim.string() + ".log";
    EXPECT_EQ(run("simulate --rig " + rig_file.string() + " " + kSimulate + " --out " + sim.string(), log), 0)
        << slurp(log);
    writeTumPoses((sim / "sweep" / "poses.txt").string(),
                  test::groundTruthPoses((sim / "ground_truth.yaml").string()));
    return (sim / "config.yaml").string();
  }

  static test::TempDir* dir_;
  static std::string room_;
};

test::TempDir* CalibrateReliability::dir_ = nullptr;
std::string CalibrateReliability::room_;

// ---------------------------------------------------------------------------------------------
// --baseline

TEST_F(CalibrateReliability, BaselineSameDataExitsZeroAndPrintsTheTable) {
  std::string log;
  const std::string out = (dir() / "again").string();
  const std::string json = (dir() / "again.json").string();
  ASSERT_EQ(calibrate(config(), out, "--threads 2 --baseline " + baseline() + " --regress-json " + json, &log), 0)
      << log;
  EXPECT_TRUE(fs::exists(out + "/results.yaml"));
  EXPECT_NE(log.find("regression against the baseline"), std::string::npos) << log;
  EXPECT_NE(log.find("all 4 lidars within"), std::string::npos) << log;
  const auto j = nlohmann::json::parse(readText(json));
  EXPECT_EQ(j["moved_count"], 0);
  EXPECT_EQ(j["lidars"].size(), 4u);
}

TEST_F(CalibrateReliability, BaselineLeftTurnedExitsFourNamingOnlyLeftAfterWritingOut) {
  const std::string cfg = perturbedCapture("left_rot", "rpy_deg: [1.5, 32.0, 88.0]", "rpy_deg: [1.5, 32.0, 88.3]");
  std::string log;
  const std::string out = (dir() / "left_rot_out").string();
  const std::string json = (dir() / "left_rot.json").string();
  EXPECT_EQ(calibrate(cfg, out, "--threads 2 --baseline " + baseline() + " --regress-json " + json, &log), 4) << log;
  // OUT is complete (exit 4 is a verdict, not a failure).
  const CalibrationResult r = io::readResults(out + "/results.yaml");
  EXPECT_EQ(r.status, CalibrationStatus::kOk);
  const auto j = nlohmann::json::parse(readText(json));
  ASSERT_EQ(j["moved"].size(), 1u) << j.dump(2);
  EXPECT_EQ(j["moved"][0], "left");
  for (const auto& l : j["lidars"]) {
    if (l["name"] == "left") {
      EXPECT_NEAR(l["rotation_deg"].get<double>(), 0.3, 0.05) << l.dump();
    } else {
      EXPECT_FALSE(l["moved"].get<bool>()) << l.dump();
    }
  }
  EXPECT_TRUE(std::regex_search(log, std::regex("left +0\\.[23][0-9]+ .*MOVED"))) << log;
  EXPECT_NE(log.find("1 of 4 lidars moved: left"), std::string::npos) << log;
}

TEST_F(CalibrateReliability, BaselineUntrustworthyResultExitsThreeOverFour) {
  // The field capture (ground only) is degenerate: 3 wins over any regression verdict. The table is
  // still printed, and OUT written with status degenerate.
  std::string error;
  const std::string field = test::cachedCapture("reliability_field", "--scene field --stops 8 --sweep-angle-deg 140 --seed 5", &error);
  ASSERT_TRUE(error.empty()) << error;
  std::string log;
  const std::string out = (dir() / "field_out").string();
  EXPECT_EQ(calibrate(field + "/config.yaml", out, "--threads 2 --baseline " + baseline(), &log), 3) << log;
  EXPECT_EQ(io::readResults(out + "/results.yaml").status, CalibrationStatus::kDegenerate);
  EXPECT_NE(log.find("regression against the baseline"), std::string::npos) << log;
}

TEST_F(CalibrateReliability, BaselineOfAnotherBaseLidarFailsBeforeTheRun) {
  std::string text = readText(baseline());
  text = std::regex_replace(text, std::regex("\nbase_lidar: top\n"), "\nbase_lidar: left\n");
  const fs::path other = dir() / "other_base" / "results.yaml";
  fs::create_directories(other.parent_path());
  std::ofstream(other) << text;
  std::string log;
  const std::string out = (dir() / "other_base_out").string();
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(calibrate(config(), out, "--baseline " + other.string(), &log), 2) << log;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0);
  EXPECT_NE(log.find("other_base/results.yaml"), std::string::npos) << log;
  EXPECT_NE(log.find("base_lidar"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(CalibrateReliability, BaselineBadToleranceIsAUsageError) {
  std::string log;
  const std::string out = (dir() / "bad_tol_out").string();
  EXPECT_EQ(calibrate(config(), out, "--baseline " + baseline() + " --rot-tol-deg -1", &log), 1) << log;
  EXPECT_FALSE(fs::exists(out));
}

// ---------------------------------------------------------------------------------------------
// Determinism

// results.yaml without the quality.runtime_s block (wall-clock seconds, the only run-dependent
// field; docs/reliability.md "Determinism").
std::string withoutRuntime(const std::string& yaml) {
  std::string out;
  std::istringstream is(yaml);
  std::string line;
  bool in_runtime = false;
  while (std::getline(is, line)) {
    if (line.rfind("  runtime_s:", 0) == 0) {
      in_runtime = true;
      continue;
    }
    if (in_runtime && line.rfind("    ", 0) == 0) continue;
    in_runtime = false;
    out += line + "\n";
  }
  return out;
}

nlohmann::json jsonWithoutRuntime(const std::string& path) {
  nlohmann::json j = nlohmann::json::parse(readText(path));
  j["quality"].erase("runtime_s");
  return j;
}

TEST_F(CalibrateReliability, SameInputSameThreadsGiveBitIdenticalResults) {
  std::string log;
  const std::string out = (dir() / "repeat").string();
  ASSERT_EQ(calibrate(config(), out, "--threads 2", &log), 0) << log;
  const fs::path a = fs::path(baseline()).parent_path(), b = out;
  const std::string ya = readText(a / "results.yaml"), yb = readText(b / "results.yaml");
  ASSERT_NE(ya.find("runtime_s:"), std::string::npos);
  EXPECT_NE(withoutRuntime(ya).find("T_base_lidar"), std::string::npos);
  EXPECT_EQ(withoutRuntime(ya), withoutRuntime(yb));
  EXPECT_EQ(jsonWithoutRuntime((a / "results.json").string()), jsonWithoutRuntime((b / "results.json").string()));
  EXPECT_EQ(readText(a / "poses.txt"), readText(b / "poses.txt"));
}

double relDiff(double a, double b) { return std::abs(a - b) / std::max({std::abs(a), std::abs(b), 1e-300}); }

TEST_F(CalibrateReliability, OneAndTwoThreadsAgreeToOneInABillion) {
  std::string log;
  const std::string out = (dir() / "one_thread").string();
  ASSERT_EQ(calibrate(config(), out, "--threads 1", &log), 0) << log;
  const CalibrationResult r1 = io::readResults(out + "/results.yaml");
  const CalibrationResult r2 = io::readResults(baseline());
  ASSERT_EQ(r1.lidars.size(), r2.lidars.size());
  double worst_T = 0.0, worst_cov = 0.0;
  for (std::size_t k = 0; k < r1.lidars.size(); ++k) {
    const auto& a = r1.lidars[k];
    const auto& b = r2.lidars[k];
    ASSERT_EQ(a.name, b.name);
    // Extrinsic entries: relative to the entry, with an absolute floor of 1e-9 (m or unitless) for
    // entries that are zero up to rounding.
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 4; ++j) {
        const double x = a.T_base_lidar.matrix()(i, j), y = b.T_base_lidar.matrix()(i, j);
        const double d = std::abs(x - y) < 1e-12 ? 0.0 : relDiff(x, y);
        worst_T = std::max(worst_T, d);
        EXPECT_LT(d, 1e-9) << a.name << " T(" << i << "," << j << ") " << x << " vs " << y;
      }
    // Covariance entries relative to the largest of their row and column scale sqrt(S_ii S_jj).
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) {
        const double scale = std::sqrt(std::abs(a.covariance(i, i) * a.covariance(j, j)));
        const double d = scale > 0 ? std::abs(a.covariance(i, j) - b.covariance(i, j)) / scale : 0.0;
        worst_cov = std::max(worst_cov, d);
        EXPECT_LT(d, 1e-9) << a.name << " covariance(" << i << "," << j << ")";
      }
  }
  std::cout << "1 vs 2 threads: worst relative extrinsic difference " << worst_T << ", covariance " << worst_cov
            << "\n";
}

// ---------------------------------------------------------------------------------------------
// Ctrl-C

struct Child {
  pid_t pid = -1;
  std::string log;
};

Child spawn(const std::string& args, const std::string& log) {
  Child c;
  c.log = log;
  c.pid = ::fork();
  if (c.pid == 0) {
    const std::string cmd = "exec " + std::string(RIGCAL_BINARY) + " " + args + " > " + log + " 2>&1";
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return c;
}

// Waits until the log contains `text` (true) or the child exits or `timeout_s` passes (false).
bool waitForLog(const Child& c, const std::string& text, double timeout_s) {
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < timeout_s) {
    if (slurp(c.log).find(text) != std::string::npos) return true;
    int status = 0;
    if (::waitpid(c.pid, &status, WNOHANG) == c.pid) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

int waitExit(const Child& c) {
  int status = 0;
  ::waitpid(c.pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

void expectNoTemporaries(const fs::path& parent) {
  for (const auto& e : fs::directory_iterator(parent)) {
    const std::string f = e.path().filename().string();
    EXPECT_EQ(f.find(".tmp-"), std::string::npos) << "left behind: " << e.path();
    EXPECT_EQ(f.find(".old-"), std::string::npos) << "left behind: " << e.path();
  }
}

// Interrupts a run once the log shows `marker`; returns the exit code.
int interruptAt(const std::string& config_path, const fs::path& out, const std::string& marker) {
  const Child c = spawn("calibrate --config " + config_path + " --out " + out.string() + " --threads 2", out.string() + ".log");
  const bool seen = waitForLog(c, marker, 20.0);
  EXPECT_TRUE(seen) << "never saw '" << marker << "':\n" << slurp(c.log);
  ::kill(c.pid, SIGINT);
  const int code = waitExit(c);
  const std::string text = slurp(c.log);
  EXPECT_NE(text.find("interrupted"), std::string::npos) << text;
  std::cout << "  SIGINT after '" << marker << "': " << text.substr(text.rfind("error:")) << std::flush;
  return code;
}

TEST_F(CalibrateReliability, InterruptDuringOptimisationLeavesNoOutput) {
  const fs::path parent = dir() / "sigint_opt";
  fs::create_directories(parent);
  EXPECT_EQ(interruptAt(config(), parent / "out", "association round 1"), 130);
  EXPECT_FALSE(fs::exists(parent / "out"));
  expectNoTemporaries(parent);
}

TEST_F(CalibrateReliability, InterruptWhileWritingKeepsTheEarlierOut) {
  const fs::path parent = dir() / "sigint_write";
  fs::create_directories(parent / "out");
  std::ofstream(parent / "out" / "results.yaml") << "earlier results\n";
  EXPECT_EQ(interruptAt(config(), parent / "out", "writing "), 130);
  EXPECT_EQ(readText(parent / "out" / "results.yaml"), "earlier results\n");
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(parent / "out")) ++n;
  EXPECT_EQ(n, 1u);
  expectNoTemporaries(parent);
}

}  // namespace

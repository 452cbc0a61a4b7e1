// OUT of `rigcal calibrate` (docs/usage.md "OUT"): rigcal never deletes what it did not write. A
// folder holding other files, a regular file, the current folder and a folder that contains the
// input are refused before any data is read (exit 1, each left as it was); an earlier rigcal
// output and, with --force, anything else is replaced whole.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include "support/cli.h"
#include "support/sim_capture.h"

namespace fs = std::filesystem;
using rigcal::test::run;
using rigcal::test::slurp;

namespace {

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

// A small simulated capture (8 stops, poses.txt) copied into a case folder: config.yaml + sweep/.
struct OutCase : ::testing::Test {
  fs::path dir;
  std::string config;
  void SetUp() override {
    std::string error;
    const std::string capture =
        rigcal::test::cachedCapture("output_folder_room", "--scene room --stops 8 --sweep-angle-deg 140 --seed 5", &error);
    ASSERT_TRUE(error.empty()) << error;
    dir = fs::temp_directory_path() / ("rigcal_output_folder_" + std::to_string(::getpid()) + "_" +
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
    fs::copy(fs::path(capture) / "sweep", dir / "sweep", fs::copy_options::recursive);
    fs::copy_file(fs::path(capture) / "config.yaml", dir / "config.yaml");
    config = (dir / "config.yaml").string();
  }
  void TearDown() override { fs::remove_all(dir); }

  // Runs calibrate from `cwd` (the case folder by default); returns the exit code, log in *text.
  int calibrate(const std::string& out, const std::string& extra, std::string* text, double* seconds,
                const fs::path& cwd = {}) {
    const std::string log = (dir / "run.log").string();
    const auto t0 = std::chrono::steady_clock::now();
    const std::string cd = "cd " + (cwd.empty() ? dir : cwd).string() + " && ";
    const int rc = std::system((cd + RIGCAL_BINARY + " calibrate --config " + config + " --threads 2 --out " + out +
                                " " + extra + " > " + log + " 2>&1").c_str());
    *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    *text = slurp(log);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  }
};

// Refused before any scan is read: exit 1 in well under the time a read takes, the message names OUT.
void expectRefusedEarly(int code, const std::string& text, double seconds, const std::string& needle) {
  EXPECT_EQ(code, 1) << text;
  EXPECT_NE(text.find(needle), std::string::npos) << text;
  EXPECT_EQ(text.find("read "), std::string::npos) << "scans were read before OUT was checked:\n" << text;
  EXPECT_LT(seconds, 5.0) << text;
}

}  // namespace

TEST_F(OutCase, FolderWithAForeignFileIsRefusedAndKept) {
  const fs::path out = dir / "results";
  fs::create_directories(out);
  write(out / "notes.txt", "my notes\n");
  std::string text;
  double s = 0;
  expectRefusedEarly(calibrate(out.string(), "", &text, &s), text, s, out.string());
  EXPECT_NE(text.find("--force"), std::string::npos) << text;
  EXPECT_EQ(slurp((out / "notes.txt").string()), "my notes\n");
}

TEST_F(OutCase, RegularFileIsRefusedAndKept) {
  const fs::path out = dir / "results.txt";
  write(out, "not a folder\n");
  std::string text;
  double s = 0;
  expectRefusedEarly(calibrate(out.string(), "", &text, &s), text, s, out.string());
  EXPECT_TRUE(fs::is_regular_file(out));
  EXPECT_EQ(slurp(out.string()), "not a folder\n");
}

TEST_F(OutCase, CurrentFolderIsRefusedBeforeTheRun) {
  std::string text;
  double s = 0;
  expectRefusedEarly(calibrate(".", "", &text, &s), text, s, "current folder");
  EXPECT_TRUE(fs::exists(dir / "config.yaml"));
  EXPECT_TRUE(fs::exists(dir / "sweep"));
}

TEST_F(OutCase, FolderContainingTheDataIsRefusedEvenWithForce) {
  std::string text;
  double s = 0;
  expectRefusedEarly(calibrate(dir.string(), "--force", &text, &s, fs::temp_directory_path()), text, s,
                     "contains the input");
  EXPECT_TRUE(fs::exists(dir / "sweep"));
}

TEST_F(OutCase, EarlierRigcalOutputIsReplacedWhole) {
  const fs::path out = dir / "out";
  std::string text;
  double s = 0;
  ASSERT_EQ(calibrate(out.string(), "", &text, &s), 0) << text;
  write(out / "stale.txt", "from an earlier run\n");  // a file the new run does not write
  const std::string first = slurp((out / "results.yaml").string());
  ASSERT_EQ(calibrate(out.string(), "", &text, &s), 0) << text;
  EXPECT_FALSE(fs::exists(out / "stale.txt")) << "OUT was merged, not replaced";
  EXPECT_TRUE(fs::exists(out / "results.yaml"));
  EXPECT_FALSE(first.empty());
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
}

TEST_F(OutCase, ForceReplacesAForeignFolder) {
  const fs::path out = dir / "results";
  fs::create_directories(out);
  write(out / "notes.txt", "my notes\n");
  std::string text;
  double s = 0;
  ASSERT_EQ(calibrate(out.string(), "--force", &text, &s), 0) << text;
  EXPECT_FALSE(fs::exists(out / "notes.txt"));
  EXPECT_TRUE(fs::exists(out / "results.yaml"));
}

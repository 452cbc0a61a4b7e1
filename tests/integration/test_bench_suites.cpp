// `rigcal bench --suite association|registration|pipeline|read --quick --json` through the binary: one
// JSON object on stdout in the schema docs/benchmarks-suites.md documents (suite, quick, tables of
// title/columns/rows, notes), and with results that say the
// measured methods worked (features found, registrations near the truth, calibration improved).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/cli.h"

#include <cmath>
#include <string>

namespace {

using nlohmann::json;

using BenchRun = rigcal::test::CapturedRun;

BenchRun runBench(const std::string& args) { return rigcal::test::runCapture("bench " + args); }

void checkSchema(const json& j);

/// Parses the run and checks the shared schema; returns the object.
json parseSuite(const BenchRun& r, const std::string& suite) {
  EXPECT_EQ(r.exit_code, 0) << r.out;
  json j = json::parse(r.out, nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << r.out;
  if (j.is_discarded()) return json::object();
  EXPECT_EQ(j.value("suite", ""), suite);
  EXPECT_EQ(j.value("quick", false), true);
  checkSchema(j);
  return j;
}

void checkSchema(const json& j) {
  EXPECT_TRUE(j.contains("tables") && j["tables"].is_array() && !j["tables"].empty());
  for (const auto& t : j.value("tables", json::array())) {
    ASSERT_TRUE(t.contains("title") && t["title"].is_string());
    ASSERT_TRUE(t.contains("columns") && t["columns"].is_array() && !t["columns"].empty());
    for (const auto& c : t["columns"]) EXPECT_TRUE(c.is_string());
    ASSERT_TRUE(t.contains("rows") && t["rows"].is_array() && !t["rows"].empty()) << t["title"];
    for (const auto& row : t["rows"]) {
      ASSERT_TRUE(row.is_array());
      EXPECT_EQ(row.size(), t["columns"].size()) << t["title"] << ": " << row.dump();
      for (const auto& v : row) EXPECT_TRUE(v.is_string() || v.is_number() || v.is_null()) << v.dump();
    }
  }
  EXPECT_TRUE(j.contains("notes") && j["notes"].is_array());
  for (const auto& n : j.value("notes", json::array())) EXPECT_TRUE(n.is_string());
}

double num(const json& j, const json::json_pointer& p) {
  if (!j.contains(p) || !j[p].is_number()) {
    ADD_FAILURE() << p.to_string() << " missing or not a number";
    return std::nan("");
  }
  return j[p].get<double>();
}

TEST(BenchSuites, AssociationQuick) {
  const json j = parseSuite(runBench("--suite association --quick --json"), "association");
  ASSERT_TRUE(j.contains("cases"));
  ASSERT_EQ(j["cases"].size(), 2u);
  for (const auto& c : j["cases"]) {
    EXPECT_GT(c.value("points", 0), 0);
    EXPECT_GT(c.value("voxel_features", 0), 0) << c.dump();
    EXPECT_GT(c.value("kdtree_planar", 0), 0) << c.dump();
    EXPECT_GT(num(c, "/voxel/cpu_s"_json_pointer), 0.0);
    EXPECT_GT(num(c, "/kdtree/cpu_s"_json_pointer), 0.0);
    // Simulated scans carry plane_id: purities are shares in (0, 1].
    const double vp = num(c, "/voxel_purity"_json_pointer), kp = num(c, "/kdtree_purity"_json_pointer);
    EXPECT_GT(vp, 0.5);
    EXPECT_LE(vp, 1.0);
    EXPECT_GT(kp, 0.5);
    EXPECT_LE(kp, 1.0);
  }
  EXPECT_TRUE(std::isfinite(num(j, "/speedup_vs_kdtree"_json_pointer)));
}

TEST(BenchSuites, RegistrationQuick) {
  const json j = parseSuite(runBench("--suite registration --quick --json"), "registration");
  ASSERT_TRUE(j.contains("solvers") && !j["solvers"].empty());
  for (const auto& s : j["solvers"]) {
    // 1 cm noise on >= 100 correspondences: every exact solver lands well within 0.5 deg / 2 cm.
    EXPECT_LT(num(s, "/error/deg"_json_pointer), 0.5) << s.dump();
    EXPECT_LT(num(s, "/error/m"_json_pointer), 0.02) << s.dump();
  }
  ASSERT_TRUE(j.contains("pairs") && !j["pairs"].empty());
  for (const char* m : {"icp_point_to_point_fs3r", "icp_point_to_plane", "pcl_gicp"}) {
    const std::string key = std::string("/summary/") + m;
    EXPECT_GT(num(j, json::json_pointer(key + "/median_cpu_s")), 0.0) << m;
    EXPECT_TRUE(std::isfinite(num(j, json::json_pointer(key + "/max_error_deg")))) << m;
  }
  // Point-to-point ICP is allowed to fail a cross-lidar pair (it does: docs/benchmarks-suites.md);
  // the plane-based methods must at least halve the 3 deg / 10 cm start error on the median pair.
  for (const char* m : {"icp_point_to_plane", "pcl_gicp"}) {
    const std::string key = std::string("/summary/") + m;
    EXPECT_LT(num(j, json::json_pointer(key + "/median_error_deg")), 1.5) << m;
    EXPECT_LT(num(j, json::json_pointer(key + "/median_error_m")), 0.05) << m;
  }
}

TEST(BenchSuites, PipelineQuick) {
  const json j = parseSuite(runBench("--suite pipeline --quick --json"), "pipeline");
  ASSERT_TRUE(j.contains("stages") && j["stages"].size() >= 4u);
  EXPECT_GT(j.value("keyframes", 0), 1);
  // The shipped start is 3 deg / 0.1 m off; both methods must end closer than they started.
  ASSERT_TRUE(j.contains("/rigcal/errors"_json_pointer));
  for (const auto& [name, e] : j["rigcal"]["errors"].items()) {
    EXPECT_LT(num(e, "/final/deg"_json_pointer), num(e, "/initial/deg"_json_pointer)) << name;
    EXPECT_LT(num(e, "/final/m"_json_pointer), num(e, "/initial/m"_json_pointer)) << name;
  }
  for (const auto& [name, e] : j["icp_calibration"]["errors"].items()) {
    EXPECT_TRUE(std::isfinite(num(e, "/final/deg"_json_pointer))) << name;
    EXPECT_TRUE(std::isfinite(num(e, "/final/m"_json_pointer))) << name;
  }
  EXPECT_GT(num(j, "/icp_calibration/gicp_calls"_json_pointer), 0.0);
  EXPECT_TRUE(std::isfinite(num(j, "/speedup_vs_icp_calibration"_json_pointer)));
}

TEST(BenchSuites, ReadQuick) {
  const json j = parseSuite(runBench("--suite read --quick --json"), "read");
  ASSERT_TRUE(j.contains("formats") && j["formats"].size() == 8u);
  const double scans = num(j, "/settings/scans"_json_pointer), per_scan = num(j, "/settings/points_per_scan"_json_pointer);
  const double checksum = num(j["formats"][0], "/checksum"_json_pointer);
  for (const auto& f : j["formats"]) {
    // Every container read back every point the sweep directory holds, with the same values.
    EXPECT_EQ(num(f, "/points"_json_pointer), scans * per_scan) << f["name"];
    EXPECT_NEAR(num(f, "/checksum"_json_pointer), checksum, 1e-9 * std::abs(checksum)) << f["name"];
    EXPECT_GT(num(f, "/points_per_s"_json_pointer), 0.0) << f["name"];
    // The streaming pass never holds the recording (`scans` keyframes): a bag reader the message
    // being decoded and the decoded scan (about 2 keyframes here, 20 bytes a point either way),
    // the PCD reader also the file and its columns, a compressed chunk's reader also the
    // compressed bytes and the decompressor's state (bzip2 at block size 9: 3.7 MB, more than a
    // quick keyframe). Null where the kernel refuses to reset the peak RSS.
    if (!f["stream_peak_to_keyframe"].is_null()) {
      const std::string name = f["name"];
      const bool holds_more = &f == &j["formats"][0] || name.find("zstd") != std::string::npos ||
                              name.find("lz4") != std::string::npos || name.find("bz2") != std::string::npos;
      const double ratio = num(f, "/stream_peak_to_keyframe"_json_pointer);
      EXPECT_GT(ratio, 0.0) << name;
      EXPECT_LT(ratio, holds_more ? 0.8 * scans : 3.0) << name;
    }
  }
  EXPECT_TRUE(std::isfinite(num(j, "/min_ratio_bag_to_sweep_directory"_json_pointer)));
}

TEST(BenchSuites, UnknownSuiteIsAUsageError) {
  const BenchRun r = runBench("--suite nonsense --json");
  EXPECT_EQ(r.exit_code, 1);
}

}  // namespace

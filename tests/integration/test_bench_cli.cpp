// `rigcal bench --suite solver --quick --json` through the binary: one JSON object on stdout with
// the documented top-level numbers, each finite (their values are the benchmark's, not checked).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/cli.h"

#include <cmath>
#include <string>

namespace {

using BenchRun = rigcal::test::CapturedRun;

BenchRun runBench(const std::string& args) { return rigcal::test::runCapture("bench " + args); }

void expectFiniteNumber(const nlohmann::json& j, const std::string& key) {
  ASSERT_TRUE(j.contains(key)) << key;
  ASSERT_TRUE(j[key].is_number()) << key << " = " << j[key].dump();
  EXPECT_TRUE(std::isfinite(j[key].get<double>())) << key;
}

TEST(BenchCli, SolverQuickJsonHasFiniteTopLevelNumbers) {
  const BenchRun r = runBench("--suite solver --quick --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);  // throws (fails) unless exactly one JSON value
  ASSERT_TRUE(j.is_object());
  expectFiniteNumber(j, "speedup_vs_4point");
  expectFiniteNumber(j, "speedup_vs_per_point");
  expectFiniteNumber(j, "speedup_vs_plane_adjustment");
  for (const char* method : {"rigcal", "per_point", "4point", "plane_adjustment"}) {
    expectFiniteNumber(j, std::string("max_error_deg_") + method);
    expectFiniteNumber(j, std::string("max_error_m_") + method);
    ASSERT_TRUE(j["methods"].contains(method)) << method;
    expectFiniteNumber(j["methods"][method], "max_error_deg");
    expectFiniteNumber(j["methods"][method], "max_error_m");
    expectFiniteNumber(j["methods"][method], "cpu_per_iteration_s");
    EXPECT_TRUE(j["methods"][method]["iterations"].is_number_integer());
  }
  for (const char* key : {"scaling", "scaling_keyframes", "scaling_features"}) {
    ASSERT_TRUE(j[key].is_array()) << key;
    EXPECT_FALSE(j[key].empty()) << key;
  }
}

TEST(BenchCli, UnknownSuiteIsAUsageError) {
  const BenchRun r = runBench("--suite nosuch --quick --json 2>/dev/null");
  EXPECT_EQ(r.exit_code, 1);
}

}  // namespace

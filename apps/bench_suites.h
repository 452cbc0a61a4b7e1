// The non-solver suites of `rigcal bench` (association, registration, pipeline); the bench
// command dispatches to it. docs/benchmarks-suites.md.
#pragma once

#include <string>

namespace rigcal::app {

/// Runs one suite and prints a table on stdout, or with json one JSON object
/// {"suite", "quick", ..., "tables": [{"title", "columns", "rows"}], "notes": [..]}.
/// Returns 0, or 1 (usage) for an unknown suite or a missing sample_data folder. `real_sweep`: the
/// pipeline suite's real sweep folder ("" = bench::findRealSweep(), "none" = skip it).
int runBenchSuite(const std::string& suite, bool quick, bool json, const std::string& real_sweep = "");

}  // namespace rigcal::app

// `rigcal regress`: compares two results.yaml and says which lidars moved (docs/reliability.md).
// Exit 0 all within, 4 any lidar moved, 1 usage, 2 a results file unreadable or not comparable.
#include <CLI/CLI.hpp>

#include <iostream>
#include <memory>
#include <string>

#include "commands.h"
#include "rigcal/core/error.h"
#include "rigcal/io/results_io.h"
#include "rigcal/pipeline/regress.h"
#include "regress_output.h"

namespace rigcal::app {

namespace {

struct RegressOptions {
  std::string baseline;
  std::string candidate;
  RegressSettings settings;
  bool json = false;
};

int runRegress(const RegressOptions& o) {
  const std::string baseline_path = resultsPath(o.baseline);
  const std::string candidate_path = resultsPath(o.candidate);
  if (std::string why; !o.settings.isValid(&why)) {
    std::cerr << "rigcal regress: " << why << "\n";
    return kUsage;
  }
  CalibrationResult baseline, candidate;
  try {
    baseline = io::readResults(baseline_path);
    candidate = io::readResults(candidate_path);
  } catch (const Error& e) {
    std::cerr << "rigcal regress: " << e.what() << "\n";
    return e.kind() == ErrorKind::kUsage ? kUsage : kData;  // a bad results file is bad input data
  } catch (const std::exception& e) {
    std::cerr << "rigcal regress: " << e.what() << "\n";
    return kData;
  }
  return printRegression(compareResults(baseline, candidate, o.settings), baseline_path, candidate_path, o.json,
                         std::cout, std::cerr, "rigcal regress");
}

}  // namespace

Command registerRegress(CLI::App& parent) {
  auto o = std::make_shared<RegressOptions>();
  CLI::App* app = parent.add_subcommand(
      "regress",
      "Has a lidar moved? Compares the extrinsics of two results.yaml (or results folders) lidar by\n"
      "lidar: d = boxminus(candidate, baseline), its rotation angle, the shift of the lidar origin,\n"
      "and the Mahalanobis distance sqrt(d^T (S_baseline + S_candidate)^-1 d). A lidar moved when any\n"
      "exceeds its limit; a lidar in only one file counts as moved.\n\n"
      "Exit codes: 0 all within, 1 usage error, 2 a results file unreadable or the two not\n"
      "            comparable (different base lidars), 4 at least one lidar moved.");
  app->add_option("--baseline", o->baseline, "the reference results.yaml (or its folder)")->required();
  app->add_option("--candidate", o->candidate, "the results.yaml (or folder) to check")->required();
  addRegressOptions(app, &o->settings);
  app->add_flag("--json", o->json, "print the comparison as JSON instead of the table");
  return Command{app, [o]() { return runRegress(*o); }};
}

}  // namespace rigcal::app

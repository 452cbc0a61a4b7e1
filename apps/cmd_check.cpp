// rigcal check: before a long run, can this capture be calibrated? Thin: loads the config, runs
// lib/pipeline's checkCapture, prints the per-lidar table and the verdict; exit 0 sufficient,
// 3 not sufficient (the reasons in words), 1 usage/config error, 2 input data error.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <memory>
#include <thread>

#include "commands.h"
#include "read_capture.h"
#include "rigcal/io/config.h"
#include "rigcal/io/load_capture.h"
#include "rigcal/core/error.h"
#include "rigcal/pipeline/check.h"

namespace rigcal::app {

namespace {

// The defaults of the options that CheckThresholds holds (one instance, not a temporary per use).
const CheckThresholds& checkDefaults() {
  static const CheckThresholds defaults;
  return defaults;
}

struct CheckOptions {
  std::string config;
  std::string data;
  int threads = 0;
  bool quiet = false;
  /// --min-rotation-deg, when given (min_rotation_given), overrides the config's check.min_rotation_deg.
  double min_rotation_deg = checkDefaults().min_rotation_deg;
  bool min_rotation_given = false;
};

int runCheck(const CheckOptions& o) {
  spdlog::set_pattern("%v");
  spdlog::set_level(o.quiet ? spdlog::level::warn : spdlog::level::info);
  {
    Config config = loadConfig(o.config);
    if (!o.data.empty()) config.data_dir = o.data;
    CheckSettings settings;
    static_cast<CheckThresholds&>(settings) = config.check;
    if (o.min_rotation_given) settings.min_rotation_deg = o.min_rotation_deg;
    settings.calibrate = io::calibrateSettings(config);
    if (o.threads > 0) settings.calibrate.num_threads = o.threads;
    const LogFn log = [](const std::string& m) { spdlog::info("  {}", m); };
    const CheckReport r = checkCapture(readCapture(config, settings.calibrate, log), settings, log);
    // The verdict is the command's output: printed even with --quiet.
    spdlog::warn("\n{}", formatCheckReport(r));
    return r.sufficient ? kOk : kUntrustworthy;
  }
}

}  // namespace

Command registerCheck(CLI::App& parent) {
  auto o = std::make_shared<CheckOptions>();
  CLI::App* app = parent.add_subcommand(
      "check",
      "Check a capture before calibrating: per lidar the scans, points, rotation covered by the base\n"
      "trajectory, plane features found at the initial guess and shared with the base lidar, and the\n"
      "predicted 1-sigma of each extrinsic (Laplace information at the initial guess). Nothing is\n"
      "optimised and nothing is written.\n\n"
      "Exit codes: 0 sufficient, 1 usage or config error, 2 input data error,\n"
      "            3 not sufficient (the reasons are printed).");
  app->add_option("--config", o->config, "calibration config YAML (see configs/default.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  app->add_option("--data", o->data, "sweep directory (overrides the config's `data`)");
  app->add_option("--threads", o->threads, "worker threads (0: config `threads`, else all cores)")
      ->check(CLI::NonNegativeNumber);
  CLI::Option* min_rotation = app->add_option(
      "--min-rotation-deg", o->min_rotation_deg,
      "sweep captures: least rotation of the base trajectory about some axis [deg] (overrides the config's "
      "check.min_rotation_deg)");
  min_rotation->capture_default_str();
  app->add_flag("--quiet", o->quiet, "print only the verdict, warnings and errors");
  return Command{app, [o, min_rotation]() {
                   o->min_rotation_given = min_rotation->count() > 0;
                   return runCheck(*o);
                 }};
}

}  // namespace rigcal::app

// rigcal calibrate: the product. Thin: parses options, echoes the resolved config, runs
// lib/pipeline's calibrate, prints progress and every file written, maps errors to exit codes.
#include <spdlog/spdlog.h>

#include <chrono>
#include <iostream>
#include <memory>
#include <thread>

#include "commands.h"
#include "io/config.h"
#include "io/error.h"
#include "pipeline/calibrate.h"

namespace rigcal::app {

namespace {

struct CalibrateOptions {
  std::string config;
  std::string data;
  std::string out;
  int threads = 0;
  bool quiet = false;
  std::string log_level = "info";
};

int runCalibrate(const CalibrateOptions& o) {
  spdlog::set_pattern("%v");
  spdlog::set_level(o.quiet ? spdlog::level::warn : spdlog::level::from_str(o.log_level));
  const auto t0 = std::chrono::steady_clock::now();
  {
    Config config = loadConfig(o.config);
    if (!o.data.empty()) config.data_dir = o.data;
    CalibrateSettings settings;
    const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    settings.num_threads = o.threads > 0 ? o.threads : (config.threads > 0 ? config.threads : hw);
    spdlog::info("rigcal calibrate: resolved config\n{}", dumpConfig(config));
    CalibrationRun run = calibrate(config, settings, [](const std::string& m) { spdlog::info("  {}", m); });
    const auto files = writeOutputs(run, o.out);
    const CalibrationResult& r = run.result;
    spdlog::info("\nresult: {} ({} iterations, {:.1f} s)", toString(r.status), r.iterations,
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    for (const auto& l : r.lidars) {
      const Vec3 t = l.T_base_lidar.translation();
      const Vec3 rpy = rpyFromRotation(l.T_base_lidar.linear()) * 180.0 / M_PI;
      spdlog::info("  {:<8} t = [{:+.4f} {:+.4f} {:+.4f}] m  rpy = [{:+.3f} {:+.3f} {:+.3f}] deg  "
                   "residual {:.1f} -> {:.1f} mm  {}",
                   l.name, t.x(), t.y(), t.z(), rpy.x(), rpy.y(), rpy.z(), 1e3 * l.residual_rms_m_before,
                   1e3 * l.residual_rms_m, l.observability.description);
    }
    for (const auto& w : r.warnings) spdlog::warn("warning: {}", w);
    spdlog::info("\nfiles written:");
    for (const auto& f : files) spdlog::info("  {}", f);
    return r.status == CalibrationStatus::kOk ? kOk : kUntrustworthy;
  }
}

}  // namespace

Command registerCalibrate(CLI::App& parent) {
  auto o = std::make_shared<CalibrateOptions>();
  CLI::App* app = parent.add_subcommand(
      "calibrate",
      "Calibrate every lidar's extrinsic from a sweep: ingest, initial trajectory, voxel association,\n"
      "staged joint bundle adjustment, covariance and observability; writes OUT/results.yaml|json,\n"
      "poses.txt, report.html|txt, merged_before|after.pcd and URDF / ROS 2 launch / Autoware files.\n"
      "OUT is replaced only when the run succeeds (written to a temporary folder, then renamed).\n\n"
      "Exit codes: 0 ok, 1 usage or config error, 2 input data error,\n"
      "            3 result not trustworthy (degenerate or not converged; files are still written).");
  app->add_option("--config", o->config, "calibration config YAML (see configs/default.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  app->add_option("--data", o->data, "sweep directory (overrides the config's `data`)");
  app->add_option("--out", o->out, "output directory (replaced atomically)")->required();
  app->add_option("--threads", o->threads, "worker threads (0: config `threads`, else all cores)")
      ->check(CLI::NonNegativeNumber);
  app->add_flag("--quiet", o->quiet, "print only warnings and errors");
  app->add_option("--log-level", o->log_level, "trace|debug|info|warn|error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  return Command{app, [o]() { return runCalibrate(*o); }};
}

Command registerReport(CLI::App& parent) {
  struct Options {
    std::string out, config;
  };
  auto o = std::make_shared<Options>();
  CLI::App* app = parent.add_subcommand(
      "report",
      "Rebuild OUT/report.html and OUT/report.txt from OUT/results.yaml and the recorded data\n"
      "(the config the run used, or --config).\n\nExit codes: 0 ok, 1 usage, 2 input data error.");
  app->add_option("out", o->out, "output folder of a calibrate run")->required()->check(CLI::ExistingDirectory);
  app->add_option("--config", o->config, "config to read the data with (default: the one recorded)");
  return Command{app, [o]() {
                   spdlog::set_pattern("%v");
                   for (const auto& f : rebuildReport(o->out, o->config)) spdlog::info("wrote {}", f);
                   return static_cast<int>(kOk);
                 }};
}

}  // namespace rigcal::app

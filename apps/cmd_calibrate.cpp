// rigcal calibrate: the product. Thin: parses options, echoes the resolved config, runs
// lib/pipeline's calibrate, prints progress and every file written, maps errors to exit codes.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <thread>

#include "commands.h"
#include "rigcal/io/config.h"
#include "rigcal/core/error.h"
#include "rigcal/io/load_capture.h"
#include "rigcal/io/output_folder.h"
#include "rigcal/io/reference_extrinsics.h"
#include "rigcal/io/results_io.h"
#include "rigcal/pipeline/calibrate.h"
#include "rigcal/pipeline/regress.h"
#include "read_capture.h"
#include "regress_output.h"

namespace rigcal::app {

namespace {

struct CalibrateOptions {
  std::string config;
  std::string data;
  std::string out;
  int threads = 0;
  bool quiet = false;
  bool force = false;          ///< replace OUT even when it is not a rigcal output folder
  std::string log_level = "info";
  std::string baseline;       ///< results.yaml (or folder) to regress OUT against; empty: none
  std::string regress_json;   ///< write the regression JSON here; empty: none
  std::string reference;      ///< reference extrinsics for the map section; empty: none
  RegressSettings regress;
};

// The exit code of a finished run (OUT written): 3 when the result is not trustworthy (its
// regression verdict cannot be trusted either), else the regression's (2 not comparable, 4 moved),
// else 0.
int finishedExitCode(bool trustworthy, int regress_code) {
  if (regress_code == kData) return kData;
  if (!trustworthy) return kUntrustworthy;
  return regress_code;
}

int runCalibrateOnce(const CalibrateOptions& o) {
  spdlog::set_pattern("%v");
  spdlog::set_level(o.quiet ? spdlog::level::warn : spdlog::level::from_str(o.log_level));
  const auto t0 = std::chrono::steady_clock::now();
  {
    // A regression baseline is read and checked before the (long) run: a bad one fails fast.
    const std::string baseline_path = o.baseline.empty() ? "" : resultsPath(o.baseline);
    if (std::string why; !o.regress.isValid(&why)) throw Error(ErrorKind::kUsage, "rigcal calibrate: " + why);
    Config config = loadConfig(o.config);
    if (!o.data.empty()) config.data_dir = o.data;
    // OUT is decided before any data is read (never replaces what rigcal did not write).
    io::checkOutputFolder(o.out, {config.data_dir, config.source_path, baseline_path}, o.force);
    CalibrationResult baseline;
    if (!baseline_path.empty()) baseline = io::readResults(baseline_path);
    if (!baseline_path.empty() && baseline.base_lidar != config.base_lidar)
      throw Error(ErrorKind::kData, baseline_path,
                  "base_lidar is '" + baseline.base_lidar + "' but the config's base_lidar is '" + config.base_lidar +
                      "': the extrinsics would be in different frames");
    CalibrateSettings settings = io::calibrateSettings(config);
    if (!o.reference.empty()) {
      const io::ReferenceExtrinsics ref = io::readReferenceExtrinsics(o.reference);
      if (!ref.base_lidar.empty() && ref.base_lidar != config.base_lidar)
        throw Error(ErrorKind::kData, o.reference,
                    "base_lidar is '" + ref.base_lidar + "' but the config's base_lidar is '" + config.base_lidar +
                        "': the extrinsics would be in different frames");
      settings.reference_extrinsics = ref.T_base_lidar;
      settings.reference_source = o.reference;
    }
    installInterruptHandler();
    settings.cancelled = [] { return interruptRequested(); };
    if (o.threads > 0) settings.num_threads = o.threads;
    spdlog::info("rigcal calibrate: resolved config\n{}", dumpConfig(config));
    const LogFn log = [](const std::string& m) { spdlog::info("  {}", m); };
    const auto t_read = std::chrono::steady_clock::now();
    Capture capture = readCapture(config, settings, log);
    const double read_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_read).count();
    CalibrationRun run = calibrate(std::move(capture), settings, log);
    run.result.runtime.insert(run.result.runtime.begin(), {"read", read_s});
    io::echoConfig(config, &run.result);
    spdlog::info("writing {}", o.out);
    const auto files = io::writeOutputFolder(run.result, run.before, run.after, o.out, settings.cancelled);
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
    spdlog::info("\ntime per stage:");
    for (const StageTiming& st : r.runtime)
      spdlog::info("  {:<40} {:8.2f} s", st.tableName(), st.seconds);
    for (const auto& w : r.warnings) spdlog::warn("warning: {}", w);
    spdlog::info("\nfiles written:");
    for (const auto& f : files) spdlog::info("  {}", f);
    const bool trustworthy = r.status == CalibrationStatus::kOk;
    if (baseline_path.empty()) return trustworthy ? kOk : kUntrustworthy;
    // The regression of OUT/results.yaml (as written, read back) against the baseline.
    const std::string candidate_path = resultsPath(o.out);
    const RegressReport report = compareResults(baseline, io::readResults(candidate_path), o.regress);
    std::cout << "\nregression against the baseline:\n" << std::flush;
    const int code = printRegression(report, baseline_path, candidate_path, false, std::cout, std::cerr,
                                     "rigcal calibrate");
    if (!o.regress_json.empty()) {
      std::ofstream f(o.regress_json);
      if (report.ok) f << regressJson(report, baseline_path, candidate_path).dump(2) << "\n";
      if (!f) throw Error(ErrorKind::kUsage, o.regress_json, "cannot write the regression JSON");
    }
    return finishedExitCode(trustworthy, code);
  }
}

// `rigcal report OUT`: OUT/report.txt and report.html again from OUT/results.yaml and the capture
// (the config recorded in the results, or config_path when given).
std::vector<std::string> rebuildReport(const std::string& out_dir, const std::string& config_path) {
  const std::string results = (std::filesystem::path(out_dir) / "results.yaml").string();
  if (!std::filesystem::exists(results))
    throw Error(ErrorKind::kUsage, results, "not found: is this the OUT folder of a calibrate run?");
  const CalibrationResult result = io::readResults(results);
  std::string path = config_path;
  if (path.empty()) {
    const auto it = result.config_echo.find("config");
    if (it == result.config_echo.end() || it->second.empty())
      throw Error(ErrorKind::kUsage, results, "no config recorded; pass --config");
    path = it->second;
  }
  const Config config = loadConfig(path);
  CalibrateSettings settings = io::calibrateSettings(config);
  settings.num_threads = 1;
  const KeyframedCapture capture = keyframeCapture(readCapture(config, settings), settings);
  if (capture.keyframe_stamps_ns != result.keyframe_stamps_ns)
    throw Error(ErrorKind::kData, path, "the capture's keyframes differ from those in " + results);
  std::vector<SE3> initial_T_B_L, final_T_B_L;
  for (const auto& l : capture.lidars) {
    const auto it = std::find_if(result.lidars.begin(), result.lidars.end(),
                                 [&](const LidarResult& r) { return r.name == l.name; });
    if (it == result.lidars.end()) throw Error(ErrorKind::kData, results, "lidars." + l.name + ": missing");
    initial_T_B_L.push_back(it->T_base_lidar_initial);
    final_T_B_L.push_back(it->T_base_lidar);
  }
  return io::rewriteReport(result, mergeClouds(capture, capture.T_W_B, initial_T_B_L),
                           mergeClouds(capture, result.T_W_B, final_T_B_L), out_dir);
}

// Any failure after Ctrl-C counts as the interrupt (exit 130): e.g. a write cut short by it.
int runCalibrate(const CalibrateOptions& o) {
  try {
    return runCalibrateOnce(o);
  } catch (const Error& e) {
    if (interruptRequested() && e.kind() != ErrorKind::kInterrupted)
      throw Error(ErrorKind::kInterrupted, std::string("interrupted (") + e.what() + ")");
    throw;
  } catch (const std::exception& e) {
    if (interruptRequested()) throw Error(ErrorKind::kInterrupted, std::string("interrupted (") + e.what() + ")");
    throw;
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
      "OUT is replaced only when the run succeeds (written to a temporary folder, then renamed), and only\n"
      "when it is absent, empty or an earlier rigcal output (else exit 1 before any work; --force).\n\n"
      "With --baseline A/results.yaml (nightly regression) OUT/results.yaml is then compared with A\n"
      "as `rigcal regress --baseline A --candidate OUT` does, and its table printed.\n\n"
      "Exit codes: 0 ok (and, with --baseline, no lidar moved), 1 usage or config error,\n"
      "            2 input data error (a scan, the sweep folder, or the baseline unreadable or of\n"
      "              another base lidar), 3 result not trustworthy (degenerate or not converged;\n"
      "              files are still written), 4 a lidar moved against --baseline (files written),\n"
      "            130 interrupted by Ctrl-C (nothing written, an earlier OUT untouched).\n"
      "            Precedence, first that applies: 130, 1, 2, 3, 4, 0 (errors 1/2/130 leave OUT as it was;\n"
      "            3 over 4: a move measured by an untrustworthy calibration is not a verdict).");
  app->add_option("--config", o->config, "calibration config YAML (see configs/default.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  app->add_option("--data", o->data, "sweep directory (overrides the config's `data`)");
  app->add_option("--out", o->out, "output directory (replaced atomically)")->required();
  app->add_option("--threads", o->threads, "worker threads (0: config `threads`, else all cores)")
      ->check(CLI::NonNegativeNumber);
  app->add_flag("--quiet", o->quiet, "print only warnings and errors");
  app->add_flag("--force", o->force,
                "replace OUT even when it exists and is not a rigcal output folder (its files are deleted)");
  app->add_option("--baseline", o->baseline,
                  "results.yaml (or its folder) to compare OUT with: has a lidar moved? (docs/reliability.md)");
  addRegressOptions(app, &o->regress);
  app->add_option("--reference", o->reference,
                  "extrinsics to compare the map quality with on the result's poses (a results.yaml, or any\n"
                  "YAML with lidars.<name>.T_base_lidar or translation_m + rpy_deg; docs/usage.md)")
      ->check(CLI::ExistingFile);
  app->add_option("--regress-json", o->regress_json, "also write the regression as JSON to this file (not in OUT)");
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

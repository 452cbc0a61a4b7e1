#include <CLI/CLI.hpp>

#include <signal.h>

#include <csignal>
#include <iostream>
#include <vector>

#include <spdlog/spdlog.h>

#include "commands.h"
#include "rigcal/core/error.h"
#include "rigcal/version.h"

namespace rigcal::app {
Command registerSimulate(CLI::App& parent, int argc, char** argv);
Command registerCalibrate(CLI::App& parent);
Command registerReport(CLI::App& parent);
Command registerRegress(CLI::App& parent);
Command registerBench(CLI::App& parent);
Command registerCheck(CLI::App& parent);
Command registerExtract(CLI::App& parent);

namespace {
volatile std::sig_atomic_t g_interrupted = 0;
void onInterrupt(int) { g_interrupted = 1; }  // async-signal-safe: one store to a sig_atomic_t
}  // namespace

void installInterruptHandler() {
  struct sigaction sa {};
  sa.sa_handler = onInterrupt;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND | SA_RESTART;  // a second Ctrl-C kills; reads and writes resume
  sigaction(SIGINT, &sa, nullptr);
}
bool interruptRequested() { return g_interrupted != 0; }
}  // namespace rigcal::app

int main(int argc, char** argv) {
  CLI::App app{
      "rigcal - target-free extrinsic calibration of every lidar on a rig by one joint\n"
      "point-cluster bundle adjustment.\n\n"
      "Exit codes: 0 ok, 1 usage or config error, 2 input data error,\n"
      "            3 result not trustworthy (degenerate / not converged), 4 a lidar moved (regress,\n"
      "            calibrate --baseline), 130 interrupted (Ctrl-C; calibrate leaves no output)."};
  app.set_version_flag("--version", std::string("rigcal ") + RIGCAL_VERSION);
  app.require_subcommand(0, 1);

  std::vector<rigcal::app::Command> commands;
  commands.push_back(rigcal::app::registerCalibrate(app));
  commands.push_back(rigcal::app::registerReport(app));
  commands.push_back(rigcal::app::registerSimulate(app, argc, argv));
  commands.push_back(rigcal::app::registerRegress(app));
  commands.push_back(rigcal::app::registerBench(app));
  commands.push_back(rigcal::app::registerCheck(app));
  commands.push_back(rigcal::app::registerExtract(app));

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : rigcal::app::kUsage;
  }
  // Every command's errors map to exit codes here, once: rigcal::Error by its kind (1 usage or
  // config, 2 input data), anything else as an input data error.
  for (const auto& c : commands) {
    if (!c.app->parsed()) continue;
    try {
      return c.run();
    } catch (const rigcal::Error& e) {
      spdlog::error("error: {}", e.what());
      return rigcal::exitCodeFor(e.kind());
    } catch (const std::exception& e) {
      spdlog::error("error: {}", e.what());
      return rigcal::app::kData;
    }
  }
  std::cout << app.help();
  return rigcal::app::kOk;
}

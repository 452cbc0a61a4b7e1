// Each subcommand registers itself on the top-level CLI11 app and returns an exit code when run.
// Exit codes (documented in --help and docs/usage.md):
//   0 ok, 1 usage or config error, 2 input data error, 3 result not trustworthy, 4 regression found,
//   130 interrupted (SIGINT; ErrorKind::kInterrupted).
#pragma once

#include <CLI/CLI.hpp>

#include <functional>

namespace rigcal::app {

enum ExitCode : int { kOk = 0, kUsage = 1, kData = 2, kUntrustworthy = 3, kMoved = 4, kInterrupted = 130 };

/// SIGINT: installInterruptHandler() makes Ctrl-C set a flag (std::sig_atomic_t, async-signal-safe)
/// instead of killing the process, for commands that poll interruptRequested() and then clean up
/// (calibrate). The handler resets itself: a second Ctrl-C kills as usual. Defined in main.cpp.
void installInterruptHandler();
bool interruptRequested();

/// A registered subcommand: the CLI11 node and the action run when it was chosen.
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

}  // namespace rigcal::app

// Running the rigcal binary from integration tests: exit code, captured output, temp folders.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>

namespace rigcal::test {

/// Runs `rigcal <args>` with stdout and stderr into `log`; returns its exit code (-1 if killed).
inline int run(const std::string& args, const std::string& log) {
  const int rc = std::system((std::string(RIGCAL_BINARY) + " " + args + " > " + log + " 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

struct CapturedRun {
  int exit_code = -1;  ///< -1 if it could not start or was killed
  std::string out;     ///< stdout only (stderr goes to the test's)
  double seconds = 0.0;
};

/// Runs `rigcal <args>` capturing its stdout (for commands whose stdout must be one JSON object).
inline CapturedRun runCapture(const std::string& args) {
  const auto t0 = std::chrono::steady_clock::now();
  CapturedRun r;
  FILE* p = popen((std::string(RIGCAL_BINARY) + " " + args).c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), p)) r.out += buf.data();
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

/// The whole file as a string ("" when missing).
inline std::string slurp(const std::string& path) {
  std::ifstream f(path);
  return {std::istreambuf_iterator<char>(f), {}};
}

/// A fresh folder under the system temp dir, removed with its contents at scope end.
struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string& name)
      : path(std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

/// results.yaml without the lines that differ by run: quality.runtime_s and
/// details.config.{config,data}; two runs on the same capture must agree on the rest to the byte.
inline std::string comparableResults(const std::string& results) {
  std::istringstream in(results);
  std::string line, out;
  bool runtime = false;
  while (std::getline(in, line)) {
    if (line == "  runtime_s:") {
      runtime = true;
      continue;
    }
    if (runtime && line.rfind("    ", 0) == 0) continue;
    runtime = false;
    if (line.rfind("    config: ", 0) == 0 || line.rfind("    data: ", 0) == 0) continue;
    out += line + "\n";
  }
  return out;
}

}  // namespace rigcal::test

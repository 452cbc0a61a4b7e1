// The error rigcal's I/O boundary throws: a category that maps to an exit code and a message that
// names the file (and line or key) and says what was expected and what was found.
// lib/core never throws for I/O; lib/io and lib/pipeline throw rigcal::Error, apps map it to exit codes.
#pragma once

#include <stdexcept>
#include <string>

namespace rigcal {

enum class ErrorKind {
  kUsage,   ///< bad command line (exit 1)
  kConfig,  ///< bad or inconsistent config file (exit 1)
  kData,    ///< unreadable, malformed or insufficient input data (exit 2)
  kInterrupted,  ///< the run was cancelled (SIGINT); nothing was written (exit 130)
};

class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  /// what() becomes "<file>: <detail>".
  Error(ErrorKind kind, const std::string& file, const std::string& detail)
      : std::runtime_error(file + ": " + detail), kind_(kind), file_(file) {}

  ErrorKind kind() const { return kind_; }
  /// The offending file, when the error names one (else empty).
  const std::string& file() const { return file_; }

 private:
  ErrorKind kind_;
  std::string file_;
};

/// Exit code of DESIGN/--help for an error kind: 1 usage or config, 2 input data, 130 interrupted
/// (128 + SIGINT, what a shell reports for a process killed by Ctrl-C).
inline int exitCodeFor(ErrorKind kind) {
  if (kind == ErrorKind::kInterrupted) return 130;
  return kind == ErrorKind::kData ? 2 : 1;
}

}  // namespace rigcal

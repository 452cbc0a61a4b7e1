#include "rigcal/io/output_folder.h"

#include <unistd.h>

#include <filesystem>
#include <system_error>

#include "rigcal/core/error.h"
#include "rigcal/io/outputs.h"
#include "rigcal/io/report.h"

namespace rigcal::io {

namespace fs = std::filesystem;

namespace {

constexpr const char* kResultsFile = "results.yaml";  // marks a rigcal output folder

void throwIfCancelled(const CancelFn& cancelled, const std::string& where) {
  if (cancelled && cancelled()) throw Error(ErrorKind::kInterrupted, "interrupted " + where);
}

fs::path canonicalOrAbsolute(const fs::path& p) {
  std::error_code ec;
  const fs::path c = fs::weakly_canonical(p, ec);
  return ec ? fs::absolute(p).lexically_normal() : c;
}

// True when `inner` is `outer` or lies below it.
bool within(const fs::path& inner, const fs::path& outer) {
  auto i = inner.begin();
  for (auto o = outer.begin(); o != outer.end(); ++o, ++i) {
    if (o->empty()) continue;  // a trailing separator
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}

}  // namespace

void checkOutputFolder(const std::string& out_dir, const std::vector<std::string>& inputs, bool force) {
  if (out_dir.empty()) throw Error(ErrorKind::kUsage, "--out: empty path");
  const fs::path out = canonicalOrAbsolute(out_dir);
  if (out == canonicalOrAbsolute(fs::current_path()) || out == out.root_path())
    throw Error(ErrorKind::kUsage, out.string(), "--out names the current folder or the root; name a folder for the results");
  for (const auto& in : inputs) {
    if (in.empty()) continue;
    if (within(canonicalOrAbsolute(in), out))
      throw Error(ErrorKind::kUsage, out.string(), "--out contains the input " + in + "; name another folder");
  }
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(out, ec);
  if (ec || !fs::exists(st) || force) return;
  if (fs::is_directory(st)) {
    if (fs::is_empty(out, ec) || fs::is_regular_file(out / kResultsFile, ec)) return;
    throw Error(ErrorKind::kUsage, out.string(),
                "--out is an existing folder that is not a rigcal output (no results.yaml) and not empty; "
                "name another folder, or pass --force to replace it");
  }
  throw Error(ErrorKind::kUsage, out.string(),
              "--out is an existing file, not a folder; name another path, or pass --force to replace it");
}

std::vector<std::string> writeOutputFolder(const CalibrationResult& result, const MergedClouds& before,
                                           const MergedClouds& after, const std::string& out_dir,
                                           const CancelFn& cancelled) {
  const fs::path out = fs::absolute(out_dir).lexically_normal();
  const fs::path parent = out.parent_path();
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw Error(ErrorKind::kUsage, parent.string(), "cannot create the output folder's parent: " + ec.message());
  const std::string tag = std::to_string(::getpid());
  const fs::path tmp = parent / (out.filename().string() + ".tmp-" + tag);
  fs::remove_all(tmp, ec);
  fs::create_directory(tmp, ec);
  if (ec) throw Error(ErrorKind::kUsage, tmp.string(), "cannot create: " + ec.message());
  std::vector<std::string> files;
  try {
    throwIfCancelled(cancelled, "before writing " + out.string());
    files = writeOutputs(result, before, after, tmp.string());
    throwIfCancelled(cancelled, "while writing " + out.string() + " (nothing was moved into place)");
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
  // Swap in: the old OUT (if any) moves aside, the new one takes its name, the old one goes.
  const fs::path old = parent / (out.filename().string() + ".old-" + tag);
  const bool had_old = fs::exists(fs::symlink_status(out, ec));
  if (had_old) fs::rename(out, old);
  fs::rename(tmp, out, ec);
  if (ec) {
    if (had_old) fs::rename(old, out);
    fs::remove_all(tmp);
    throw Error(ErrorKind::kUsage, out.string(), "cannot move the results into place: " + ec.message());
  }
  if (had_old) fs::remove_all(old, ec);
  for (auto& f : files) f = (out / fs::path(f).filename()).string();
  return files;
}

std::vector<std::string> rewriteReport(const CalibrationResult& result, const MergedClouds& before,
                                       const MergedClouds& after, const std::string& out_dir) {
  // Write beside, then rename over the old report files one by one (each file whole).
  const fs::path tmp = fs::path(out_dir) / (".report.tmp-" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  std::vector<std::string> written;
  try {
    for (const auto& f : writeReport(result, before, after, tmp.string())) {
      const fs::path dst = fs::path(out_dir) / fs::path(f).filename();
      fs::rename(f, dst);
      written.push_back(dst.string());
    }
  } catch (...) {
    fs::remove_all(tmp);
    throw;
  }
  fs::remove_all(tmp);
  return written;
}

}  // namespace rigcal::io

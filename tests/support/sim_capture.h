// A small simulated capture for CLI tests: `rigcal simulate` through the binary, plus a poses.txt
// of the true base poses in the sweep directory so that `rigcal calibrate` skips the ICP
// trajectory (seconds instead of tens of seconds on a loaded machine).
#pragma once

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "rigcal/io/tum_poses.h"
#include "support/cli.h"

namespace rigcal::test {

/// The `poses:` list of a ground_truth.yaml (lines `- {stamp_ns: N, T_world_base: [[..4x4..]]}`).
inline std::vector<StampedPose> groundTruthPoses(const std::string& ground_truth_yaml) {
  std::ifstream in(ground_truth_yaml);
  std::vector<StampedPose> out;
  std::string line;
  while (std::getline(in, line)) {
    const auto s = line.find("stamp_ns:"), t = line.find("T_world_base:");
    if (s == std::string::npos || t == std::string::npos) continue;
    StampedPose p;
    p.stamp_ns = std::stoll(line.substr(s + 9));
    std::string m = line.substr(t + 13);
    for (char& c : m)
      if (c == '[' || c == ']' || c == ',' || c == '}') c = ' ';
    std::istringstream is(m);
    Eigen::Matrix4d T;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) is >> T(r, c);
    p.T_W_B.matrix() = T;
    out.push_back(p);
  }
  return out;
}

/// Simulates into `dir` (sweep/, config.yaml, ground_truth.yaml) with the given extra simulate
/// options and writes sweep/poses.txt of the true base poses. Returns "" or the failure log.
inline std::string simulateCapture(const std::string& dir, const std::string& options) {
  const std::string log = dir + ".simulate.log";
  if (run("simulate --rig car-roof-4 " + options + " --out " + dir, log) != 0) return "simulate failed: " + slurp(log);
  const auto poses = groundTruthPoses(dir + "/ground_truth.yaml");
  if (poses.empty()) return "no poses in " + dir + "/ground_truth.yaml";
  writeTumPoses(dir + "/sweep/poses.txt", poses);
  return "";
}

/// simulateCapture, cached across the processes of one test binary (ctest runs every test case in
/// its own process): the capture is made once into a temporary folder and renamed into
/// <tmp>/rigcal_test_captures/<name>; later calls (and concurrent ones, which lose the rename race)
/// use it. The cache is keyed by `name`, the options and the rigcal binary's modification time, so a
/// rebuilt simulator makes a fresh capture. Returns the folder, or "" with *error set.
inline std::string cachedCapture(const std::string& name, const std::string& options, std::string* error) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto mtime = fs::last_write_time(RIGCAL_BINARY, ec).time_since_epoch().count();
  const std::string key = name + "_" + std::to_string(std::hash<std::string>{}(options + std::to_string(mtime)));
  const fs::path cache = fs::temp_directory_path() / "rigcal_test_captures";
  const fs::path dst = cache / key;
  if (fs::exists(dst / "sweep" / "poses.txt")) return dst.string();
  fs::create_directories(cache, ec);
  const fs::path tmp = cache / (key + ".tmp-" + std::to_string(::getpid()));
  fs::remove_all(tmp, ec);
  *error = simulateCapture(tmp.string(), options);
  if (!error->empty()) return "";
  fs::rename(tmp, dst, ec);  // fails when another process was first: use theirs
  if (ec) fs::remove_all(tmp, ec);
  // Captures of earlier builds (same name, other key) go.
  for (fs::directory_iterator it(cache, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string f = it->path().filename().string();
    if (f.rfind(name + "_", 0) == 0 && f.find(".tmp-") == std::string::npos && it->path() != dst) {
      std::error_code rec;
      fs::remove_all(it->path(), rec);
    }
  }
  fs::remove(tmp.string() + ".simulate.log", ec);
  return dst.string();
}

}  // namespace rigcal::test

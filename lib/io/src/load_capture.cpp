#include "rigcal/io/load_capture.h"

#include <algorithm>
#include <filesystem>
#include <thread>

#include "rigcal/core/error.h"
#include "rigcal/io/point_file.h"
#include "rigcal/io/sweep_dir.h"
#include "rigcal/io/tum_poses.h"

namespace rigcal::io {

namespace {

std::vector<std::string> orderedNames(const Config& config) {
  std::vector<std::string> names = {config.base_lidar};
  for (const auto& l : config.lidars)
    if (l.name != config.base_lidar) names.push_back(l.name);
  return names;
}

void readAll(const Config& config, const LidarFiles& files, LidarRecording* out, const CancelFn& cancelled) {
  out->scans.reserve(files.files.size());
  for (const auto& f : files.files) {
    if (cancelled && cancelled()) throw Error(ErrorKind::kInterrupted, "interrupted while reading " + files.dir);
    ReadOptions options = config.readOptions(files.name);
    options.stamp_ns = f.stamp_ns;
    PointFileResult r = readPointFile(f.path, options);
    r.scan.stamp_ns = f.stamp_ns;
    out->points += static_cast<std::int64_t>(r.stats.points_kept);
    out->dropped += static_cast<std::int64_t>(r.stats.points_read - r.stats.points_kept);
    out->scans.push_back(std::move(r.scan));
  }
  out->files = static_cast<int>(files.files.size());
}

}  // namespace

Capture loadCapture(const Config& config, const LogFn& log, const CancelFn& cancelled) {
  const std::vector<std::string> names = orderedNames(config);
  const SweepListing listing = listSweepDirectory(config.data_dir, names);
  Capture cap;
  cap.mode = config.capture.mode;
  cap.source = config.source_path;
  for (const auto& name : names) {
    const auto it = std::find_if(listing.lidars.begin(), listing.lidars.end(),
                                 [&](const LidarFiles& l) { return l.name == name; });
    if (it == listing.lidars.end()) throw Error(ErrorKind::kData, config.data_dir, "no folder for lidar '" + name + "'");
    LidarRecording rec;
    rec.name = name;
    rec.source = (std::filesystem::path(config.data_dir) / name).lexically_normal().string();
    if (name == config.base_lidar)
      rec.initial_extrinsic = SE3::Identity();
    else if (const LidarSettings* ls = config.lidar(name))
      rec.initial_extrinsic = ls->initial_extrinsic;
    if (const LidarSettings* ls = config.lidar(name)) rec.noise = ls->noise;
    readAll(config, *it, &rec, cancelled);
    if (log) log("read " + name + ": " + std::to_string(rec.files) + " scans, " + std::to_string(rec.points) + " points");
    cap.lidars.push_back(std::move(rec));
  }
  if (!listing.poses_path.empty() && config.capture.mode != CaptureMode::kStatic) {
    cap.base_poses = readTumPoses(listing.poses_path);
    cap.base_poses_source = listing.poses_path;
  }
  return cap;
}

CalibrateSettings calibrateSettings(const Config& config) {
  CalibrateSettings s;
  s.keyframes = config.keyframes;
  s.schedule = config.solver;
  s.association = config.association;
  s.initial_guess = config.initial_guess;
  s.trajectory = config.trajectory;
  s.covariance = config.covariance;
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  s.num_threads = config.threads > 0 ? config.threads : hw;
  return s;
}

void echoConfig(const Config& config, CalibrationResult* result) {
  result->config_echo["config"] = std::filesystem::absolute(config.source_path).lexically_normal().string();
  result->config_echo["data"] = std::filesystem::absolute(config.data_dir).lexically_normal().string();
}

}  // namespace rigcal::io

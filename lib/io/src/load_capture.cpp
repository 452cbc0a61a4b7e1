#include "rigcal/io/load_capture.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <thread>

#include "rigcal/core/error.h"
#include "rigcal/io/bag/bag_scans.h"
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

// The reader's filter (point_file.h) on a decoded bag scan: points at the origin and outside the
// lidar's range window are dropped; fewer than min_valid_points left is an input error.
void filterScan(const ReadOptions& o, const std::string& where, Scan* scan, LidarRecording* rec) {
  const Eigen::Index n = scan->points.cols();
  Eigen::Index kept = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d p = scan->points.col(i).cast<double>();
    const double range = p.norm();
    if (range < o.zero_range_m || range < o.min_range_m || range > o.max_range_m) continue;
    const auto dst = static_cast<std::size_t>(kept), src = static_cast<std::size_t>(i);
    scan->points.col(kept) = scan->points.col(i);
    if (!scan->intensity.empty()) scan->intensity[dst] = scan->intensity[src];
    if (!scan->time_s.empty()) scan->time_s[dst] = scan->time_s[src];
    ++kept;
  }
  rec->dropped += n - kept;
  rec->points += kept;
  if (static_cast<std::size_t>(kept) < o.min_valid_points)
    throw Error(ErrorKind::kData, where,
                "only " + std::to_string(kept) + " valid points of " + std::to_string(n) + " in the message at stamp " +
                    std::to_string(scan->stamp_ns) + " ns; at least " + std::to_string(o.min_valid_points) + " required");
  scan->points.conservativeResize(3, kept);
  if (!scan->intensity.empty()) scan->intensity.resize(static_cast<std::size_t>(kept));
  if (!scan->time_s.empty()) scan->time_s.resize(static_cast<std::size_t>(kept));
}

bag::ScanDecodeOptions decodeOptions(const Config& config) {
  bag::ScanDecodeOptions d;
  d.time_field = config.capture.time_field;
  if (!d.time_field.empty() && d.time_field != "none") {
    if (config.capture.time_unit_s == 1.0) d.time_unit = bag::TimeUnit::kSeconds;
    else if (config.capture.time_unit_s == 1e-9) d.time_unit = bag::TimeUnit::kNanoseconds;
    else throw Error(ErrorKind::kConfig, config.source_path, "capture.time_unit: a ROS bag's time field is read in s or ns");
    d.time_absolute = config.capture.time_reference == TimeReference::kAbsolute;
  }
  return d;
}

// Every lidar's scans from the bags, streamed in log-time order (one message decoded at a time).
void readBags(const Config& config, const std::vector<std::string>& names, const LogFn& log,
              const CancelFn& cancelled, Capture* cap) {
  std::vector<bag::LidarTopic> topics;
  for (const auto& name : names) topics.push_back({config.lidar(name)->topic, decodeOptions(config)});
  bag::BagScanStream stream(config.bags, topics);
  std::size_t k = 0;
  Scan scan;
  while (stream.next(k, scan)) {
    if (cancelled && cancelled()) throw Error(ErrorKind::kInterrupted, "interrupted while reading " + config.bags.front());
    LidarRecording& rec = cap->lidars[k];
    filterScan(config.readOptions(rec.name), rec.source, &scan, &rec);
    rec.scans.push_back(std::move(scan));
    scan = Scan{};
  }
  for (LidarRecording& rec : cap->lidars) {
    std::stable_sort(rec.scans.begin(), rec.scans.end(),
                     [](const Scan& a, const Scan& b) { return a.stamp_ns < b.stamp_ns; });
    for (std::size_t i = 1; i < rec.scans.size(); ++i)
      if (rec.scans[i].stamp_ns == rec.scans[i - 1].stamp_ns)
        throw Error(ErrorKind::kData, rec.source,
                    "two messages with header stamp " + std::to_string(rec.scans[i].stamp_ns) + " ns");
    rec.files = static_cast<int>(rec.scans.size());
    if (log) log("read " + rec.name + ": " + std::to_string(rec.files) + " scans, " + std::to_string(rec.points) + " points");
  }
}

LidarRecording recordingOf(const Config& config, const std::string& name) {
  LidarRecording rec;
  rec.name = name;
  if (name == config.base_lidar)
    rec.initial_extrinsic = SE3::Identity();
  else if (const LidarSettings* ls = config.lidar(name))
    rec.initial_extrinsic = ls->initial_extrinsic;
  if (const LidarSettings* ls = config.lidar(name)) rec.noise = ls->noise;
  return rec;
}

}  // namespace

Capture loadCapture(const Config& config, const LogFn& log, const CancelFn& cancelled) {
  const std::vector<std::string> names = orderedNames(config);
  Capture cap;
  cap.mode = config.capture.mode;
  cap.source = config.source_path;
  std::string poses_path = config.poses_path;
  if (!config.bags.empty()) {
    for (const auto& name : names) {
      cap.lidars.push_back(recordingOf(config, name));
      cap.lidars.back().source = config.bags.front() + " topic " + config.lidar(name)->topic;
    }
    readBags(config, names, log, cancelled, &cap);
  } else {
    const SweepListing listing = listSweepDirectory(config.data_dir, names);
    if (poses_path.empty()) poses_path = listing.poses_path;
    for (const auto& name : names) {
      const auto it = std::find_if(listing.lidars.begin(), listing.lidars.end(),
                                   [&](const LidarFiles& l) { return l.name == name; });
      if (it == listing.lidars.end()) throw Error(ErrorKind::kData, config.data_dir, "no folder for lidar '" + name + "'");
      LidarRecording rec = recordingOf(config, name);
      rec.source = (std::filesystem::path(config.data_dir) / name).lexically_normal().string();
      readAll(config, *it, &rec, cancelled);
      if (log) log("read " + name + ": " + std::to_string(rec.files) + " scans, " + std::to_string(rec.points) + " points");
      cap.lidars.push_back(std::move(rec));
    }
  }
  if (!poses_path.empty() && config.capture.mode != CaptureMode::kStatic) {
    cap.base_poses = readTumPoses(poses_path);
    cap.base_poses_source = poses_path;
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
  s.uncertainty = config.uncertainty;
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  s.num_threads = config.threads > 0 ? config.threads : hw;
  return s;
}

void echoConfig(const Config& config, CalibrationResult* result) {
  result->config_echo["config"] = std::filesystem::absolute(config.source_path).lexically_normal().string();
  result->config_echo["data"] = std::filesystem::absolute(config.data_dir).lexically_normal().string();
}

}  // namespace rigcal::io

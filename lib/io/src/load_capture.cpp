#include "rigcal/io/load_capture.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <thread>

#include "rigcal/core/error.h"
#include "rigcal/io/bag/bag_scans.h"
#include "rigcal/io/bag/pose_messages.h"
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

// A sweep directory scan by scan: lidar by lidar, each lidar's files in stamp order.
class SweepScanSource final : public ScanSource {
 public:
  SweepScanSource(const Config& config, const std::vector<std::string>& names, const CancelFn& cancelled)
      : config_(config), cancelled_(cancelled) {
    const SweepListing listing = listSweepDirectory(config.data_dir, names);
    for (const auto& name : names) {
      const auto it = std::find_if(listing.lidars.begin(), listing.lidars.end(),
                                   [&](const LidarFiles& l) { return l.name == name; });
      if (it == listing.lidars.end()) throw Error(ErrorKind::kData, config.data_dir, "no folder for lidar '" + name + "'");
      LidarRecording rec = recordingOf(config, name);
      rec.source = (std::filesystem::path(config.data_dir) / name).lexically_normal().string();
      skeleton_.lidars.push_back(std::move(rec));
      files_.push_back(*it);
    }
    poses_path_ = listing.poses_path;
  }
  const Capture& skeleton() const override { return skeleton_; }
  Capture& skeleton() { return skeleton_; }
  const std::string& posesPath() const { return poses_path_; }

  std::vector<ScanCounts> forEachScan(const std::vector<bool>& wanted, const Sink& sink) override {
    std::vector<ScanCounts> counts(files_.size());
    for (std::size_t k = 0; k < files_.size(); ++k) {
      if (!wanted.at(k)) continue;
      for (const auto& f : files_[k].files) {
        if (cancelled_ && cancelled_())
          throw Error(ErrorKind::kInterrupted, "interrupted while reading " + files_[k].dir);
        ReadOptions options = config_.readOptions(files_[k].name);
        options.stamp_ns = f.stamp_ns;
        PointFileResult r = readPointFile(f.path, options);
        r.scan.stamp_ns = f.stamp_ns;
        counts[k].points += static_cast<std::int64_t>(r.stats.points_kept);
        counts[k].dropped += static_cast<std::int64_t>(r.stats.points_read - r.stats.points_kept);
        ++counts[k].scans;
        sink(k, std::move(r.scan));
      }
    }
    return counts;
  }

 private:
  const Config& config_;
  CancelFn cancelled_;
  Capture skeleton_;
  std::vector<LidarFiles> files_;
  std::string poses_path_;
};

// ROS bags scan by scan, in log-time order over all wanted lidars (one message decoded at a time).
class BagScanSource final : public ScanSource {
 public:
  BagScanSource(const Config& config, const std::vector<std::string>& names, const CancelFn& cancelled)
      : config_(config), cancelled_(cancelled) {
    std::vector<bag::LidarTopic> topics;
    for (const auto& name : names) {
      topics.push_back({config.lidar(name)->topic, decodeOptions(config)});
      skeleton_.lidars.push_back(recordingOf(config, name));
      skeleton_.lidars.back().source = config.bags.front() + " topic " + config.lidar(name)->topic;
    }
    stream_ = std::make_unique<bag::BagScanStream>(config.bags, topics);
  }
  const Capture& skeleton() const override { return skeleton_; }
  Capture& skeleton() { return skeleton_; }

  std::vector<ScanCounts> forEachScan(const std::vector<bool>& wanted, const Sink& sink) override {
    const std::size_t n = skeleton_.lidars.size();
    std::vector<std::size_t> lidars;
    for (std::size_t k = 0; k < n; ++k)
      if (wanted.at(k)) lidars.push_back(k);
    stream_->select(lidars);
    std::vector<ScanCounts> counts(n);
    std::vector<std::vector<std::int64_t>> stamps(n);
    std::size_t k = 0;
    Scan scan;
    while (stream_->next(k, scan)) {
      if (cancelled_ && cancelled_())
        throw Error(ErrorKind::kInterrupted, "interrupted while reading " + config_.bags.front());
      const LidarRecording& rec = skeleton_.lidars[k];
      LidarRecording tally;
      filterScan(config_.readOptions(rec.name), rec.source, &scan, &tally);
      counts[k].points += tally.points;
      counts[k].dropped += tally.dropped;
      ++counts[k].scans;
      stamps[k].push_back(scan.stamp_ns);
      sink(k, std::move(scan));
      scan = Scan{};
    }
    for (std::size_t j = 0; j < n; ++j) {
      std::sort(stamps[j].begin(), stamps[j].end());
      const auto dup = std::adjacent_find(stamps[j].begin(), stamps[j].end());
      if (dup != stamps[j].end())
        throw Error(ErrorKind::kData, skeleton_.lidars[j].source,
                    "two messages with header stamp " + std::to_string(*dup) + " ns");
    }
    return counts;
  }

 private:
  const Config& config_;
  CancelFn cancelled_;
  Capture skeleton_;
  std::unique_ptr<bag::BagScanStream> stream_;
};

}  // namespace

std::unique_ptr<ScanSource> openScanSource(const Config& config, const CancelFn& cancelled) {
  const std::vector<std::string> names = orderedNames(config);
  std::unique_ptr<ScanSource> source;
  std::string poses_path = config.poses_path;
  Capture* skeleton = nullptr;
  if (!config.bags.empty()) {
    auto bags = std::make_unique<BagScanSource>(config, names, cancelled);
    skeleton = &bags->skeleton();
    source = std::move(bags);
  } else {
    auto sweep = std::make_unique<SweepScanSource>(config, names, cancelled);
    if (poses_path.empty()) poses_path = sweep->posesPath();
    skeleton = &sweep->skeleton();
    source = std::move(sweep);
  }
  skeleton->mode = config.capture.mode;
  skeleton->source = config.source_path;
  if (!poses_path.empty() && config.capture.mode != CaptureMode::kStatic) {
    skeleton->base_poses = readTumPoses(poses_path);
    skeleton->base_poses_source = poses_path;
  }
  if (!config.poses_topic.empty() && config.capture.mode != CaptureMode::kStatic) {
    skeleton->motion_poses = bag::readBagPoses(config.bags, config.poses_topic);
    skeleton->motion_poses_source = config.bags.front() + " topic " + config.poses_topic;
  }
  return source;
}

Capture loadCapture(const Config& config, const LogFn& log, const CancelFn& cancelled) {
  const std::unique_ptr<ScanSource> source = openScanSource(config, cancelled);
  Capture cap = source->skeleton();
  const std::vector<ScanCounts> counts = source->forEachScan(
      std::vector<bool>(cap.lidars.size(), true),
      [&](std::size_t k, Scan&& scan) { cap.lidars[k].scans.push_back(std::move(scan)); });
  for (std::size_t k = 0; k < cap.lidars.size(); ++k) {
    LidarRecording& rec = cap.lidars[k];
    // A bag's messages come in log-time order; the capture holds them in stamp order.
    std::stable_sort(rec.scans.begin(), rec.scans.end(),
                     [](const Scan& a, const Scan& b) { return a.stamp_ns < b.stamp_ns; });
    rec.points = counts[k].points;
    rec.dropped = counts[k].dropped;
    rec.files = counts[k].scans;
    if (log) log("read " + rec.name + ": " + std::to_string(rec.files) + " scans, " + std::to_string(rec.points) + " points");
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

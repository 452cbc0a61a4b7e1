// The `read` suite of `rigcal bench` (docs/benchmarks-suites.md): reading the same points from a
// sweep directory (binary PCD files, io::readPointFile as the loader reads them) and from each bag
// container rigcal reads, in points per second. The bags are written here by tiny writers for this
// benchmark only (read_throughput_writers.cpp: MCAP with uncompressed, zstd and lz4 chunks, ROS 1
// bag v2.0 with uncompressed, bz2 and lz4 chunks, rosbag2 SQLite); the correctness tests use
// independent Python writers.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "rigcal/core/scan.h"

namespace rigcal::bench {

struct ReadSuiteSettings {
  int scans = 40;             ///< scans written [-]
  int points = 100'000;       ///< points per scan (x y z intensity t, float32) [-]
  int repeats = 3;            ///< alternating read passes per format; the median is reported [-]
  std::string dir;            ///< where the files go; empty: a fresh folder under the temp directory
};

struct ReadFormatRun {
  std::string name;           ///< "sweep directory (PCD)", "MCAP", ...
  std::size_t points = 0;     ///< points read per pass
  std::size_t bytes = 0;      ///< bytes on disk
  double cpu_s = 0.0;         ///< median process CPU time of one pass [s]
  double wall_s = 0.0;        ///< median wall time of one pass [s]
  double points_per_s = 0.0;  ///< points / cpu_s
  double ratio = 0.0;         ///< points_per_s / the sweep directory's
  /// sum over the points read of x + 2 y + 3 z + 4 time + stamp offset: equal for every format
  /// when each reads the same points
  double checksum = 0.0;
  /// The streaming read (io::openScanSource, each scan dropped once decoded, as the stop-detection
  /// passes read): the process's peak resident memory during the pass above its resident memory
  /// before it (VmHWM reset through /proc/self/clear_refs, then VmHWM - VmRSS) [bytes]; -1 when the
  /// kernel does not allow the reset (not measured).
  double stream_peak_extra_bytes = -1.0;
  /// One keyframe's points as decoded: one scan of settings.points points, 20 bytes a point
  /// (x y z, intensity, time as float32) [bytes].
  double keyframe_bytes = 0.0;
  /// stream_peak_extra_bytes / keyframe_bytes (-1: not measured) [-]
  double stream_peak_ratio = -1.0;
};

struct ReadSuiteResult {
  std::vector<ReadFormatRun> formats;  ///< the sweep directory first
  double total_s = 0.0;
};

ReadSuiteResult runReadSuite(const ReadSuiteSettings& settings);

/// The benchmark's bag writers (one topic "/lidar/points", sensor_msgs PointCloud2 with float32
/// fields x y z intensity time, time relative to header.stamp [s]), one chunk per scan; return ""
/// or the error. MCAP `compression`: "" (uncompressed), "zstd" or "lz4"; ROS 1: "none", "bz2" or
/// "lz4".
std::string writeBenchMcap(const std::string& path, const std::vector<Scan>& scans,
                           const std::string& compression = "");
std::string writeBenchRos1(const std::string& path, const std::vector<Scan>& scans,
                           const std::string& compression = "none");
std::string writeBenchRosbag2(const std::string& path, const std::vector<Scan>& scans);

}  // namespace rigcal::bench

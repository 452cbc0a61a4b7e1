#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <unistd.h>

#include "rigcal/bench/read_throughput.h"
#include "rigcal/core/error.h"
#include "rigcal/io/config.h"
#include "rigcal/io/load_capture.h"
#include "rigcal/io/point_file_write.h"
#include "measure.h"

namespace rigcal::bench {

namespace {

namespace fs = std::filesystem;

using measure::processCpu;
using measure::procStatusBytes;
using measure::resetPeakRss;
using measure::wallNow;

// Scans of a lidar in a 30 m room: points on a sphere shell 2..30 m, intensity, time in [0, 0.1) s.
std::vector<Scan> makeScans(int scans, int points) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  std::vector<Scan> out;
  for (int k = 0; k < scans; ++k) {
    Scan s;
    s.stamp_ns = 1'700'000'000'000'000'000 + std::int64_t(k) * 100'000'000;
    s.points.resize(3, points);
    s.intensity.resize(static_cast<std::size_t>(points));
    s.time_s.resize(static_cast<std::size_t>(points));
    s.label.assign(static_cast<std::size_t>(points), -1);
    for (int i = 0; i < points; ++i) {
      const float az = 6.2831853f * u(rng), el = 0.6f * (u(rng) - 0.5f), r = 2.f + 28.f * u(rng);
      s.points.col(i) = Eigen::Vector3f(r * std::cos(el) * std::cos(az), r * std::cos(el) * std::sin(az), r * std::sin(el));
      s.intensity[static_cast<std::size_t>(i)] = 255.f * u(rng);
      s.time_s[static_cast<std::size_t>(i)] = 0.1f * float(i) / float(points);
    }
    out.push_back(std::move(s));
  }
  return out;
}

std::size_t sizeOnDisk(const fs::path& p) {
  if (fs::is_regular_file(p)) return static_cast<std::size_t>(fs::file_size(p));
  std::size_t n = 0;
  for (const auto& e : fs::recursive_directory_iterator(p))
    if (e.is_regular_file()) n += static_cast<std::size_t>(e.file_size());
  return n;
}

// The peak resident memory a streaming pass over `config` adds [bytes], -1 when not measurable:
// every scan is decoded and filtered as loadCapture reads it, then dropped.
double streamPeakExtraBytes(const Config& config, std::size_t* points) {
  malloc_trim(0);  // free heap pages back to the system: the pass must touch new pages to grow
  const double before = procStatusBytes("VmRSS");
  if (before < 0.0 || !resetPeakRss()) return -1.0;
  *points = 0;
  {
    const std::unique_ptr<ScanSource> source = io::openScanSource(config);
    source->forEachScan({true}, [&](std::size_t, Scan&& scan) { *points += scan.size(); });
  }
  const double peak = procStatusBytes("VmHWM");
  return peak < 0.0 ? -1.0 : std::max(0.0, peak - before);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

}  // namespace

ReadSuiteResult runReadSuite(const ReadSuiteSettings& settings) {
  const double t_start = wallNow();
  const bool own_dir = settings.dir.empty();
  const fs::path dir = own_dir ? fs::temp_directory_path() / ("rigcal_bench_read_" + std::to_string(::getpid()))
                               : fs::path(settings.dir);
  fs::remove_all(dir);
  fs::create_directories(dir / "sweep" / "lidar");
  const std::vector<Scan> scans = makeScans(settings.scans, settings.points);

  struct Input {
    std::string name;
    fs::path path;
    std::string yaml;
  };
  std::vector<Input> inputs;
  std::string error;
  for (const Scan& s : scans)
    if (!io::writeSweepPcd((dir / "sweep" / "lidar" / (std::to_string(s.stamp_ns) + ".pcd")).string(), s, &error))
      throw Error(ErrorKind::kData, error);
  const std::string lidar = "base_lidar: lidar\nlidars:\n  lidar: {min_range_m: 0.3, max_range_m: 200";
  inputs.push_back({"sweep directory (binary PCD)", dir / "sweep", "data: " + (dir / "sweep").string() + "\n" + lidar + "}\n"});
  struct Bag {
    const char* name;
    const char* file;
    const char* compression;  ///< the chunks' (MCAP: "" = uncompressed; ROS 1: "none"); "" for SQLite
  };
  const Bag bags[] = {{"MCAP (uncompressed chunks, no summary)", "bench.mcap", ""},
                      {"ROS 1 bag (uncompressed chunks, no index)", "bench.bag", "none"},
                      {"rosbag2 SQLite (.db3)", "bench.db3", ""},
                      {"MCAP (zstd chunks, no summary)", "bench_zstd.mcap", "zstd"},
                      {"MCAP (lz4 chunks, no summary)", "bench_lz4.mcap", "lz4"},
                      {"ROS 1 bag (bz2 chunks, no index)", "bench_bz2.bag", "bz2"},
                      {"ROS 1 bag (lz4 chunks, no index)", "bench_lz4.bag", "lz4"}};
  for (const auto& [name, file, compression] : bags) {
    const fs::path p = dir / file;
    const std::string ext = p.extension().string();
    const std::string e = ext == ".mcap" ? writeBenchMcap(p.string(), scans, compression)
                          : ext == ".bag" ? writeBenchRos1(p.string(), scans, compression)
                                          : writeBenchRosbag2(p.string(), scans);
    if (!e.empty()) throw Error(ErrorKind::kData, e);
    inputs.push_back({name, p, "data: " + p.string() + "\n" + lidar + ", topic: /lidar/points}\n"});
  }

  // Peak memory of one streaming pass per format, before the timed passes (whose freed scans the
  // allocator could otherwise hand back without touching new pages). The files are in the page
  // cache, which is not resident memory of the process.
  std::vector<double> stream_peak(inputs.size(), -1.0);
  for (std::size_t f = 0; f < inputs.size(); ++f) {
    const Config config = parseConfig(inputs[f].yaml, "bench-read.yaml", dir.string());
    std::size_t streamed = 0;
    stream_peak[f] = streamPeakExtraBytes(config, &streamed);
    if (streamed != static_cast<std::size_t>(settings.scans) * static_cast<std::size_t>(settings.points))
      throw Error(ErrorKind::kData, inputs[f].path.string(),
                  "the streaming pass read " + std::to_string(streamed) + " points, not every point written");
  }
  // Passes alternate over the formats (format 0, 1, ..., 7, 0, 1, ...), each a full io::loadCapture:
  // what `rigcal calibrate` does to read the capture (decode, range filter, per-point time).
  std::vector<std::vector<double>> cpu(inputs.size()), wall(inputs.size());
  std::vector<std::size_t> points(inputs.size(), 0);
  std::vector<double> sums(inputs.size(), 0.0);
  for (int rep = 0; rep < std::max(settings.repeats, 1); ++rep) {
    for (std::size_t f = 0; f < inputs.size(); ++f) {
      const Config config = parseConfig(inputs[f].yaml, "bench-read.yaml", dir.string());
      const double c0 = processCpu(), w0 = wallNow();
      const Capture capture = io::loadCapture(config);
      cpu[f].push_back(processCpu() - c0);
      wall[f].push_back(wallNow() - w0);
      points[f] = 0;
      sums[f] = 0.0;
      for (const Scan& s : capture.lidars.at(0).scans) {
        points[f] += s.size();
        sums[f] += 1e-9 * double(s.stamp_ns - scans.front().stamp_ns);
        for (Eigen::Index i = 0; i < s.points.cols(); ++i)
          sums[f] += double(s.points(0, i)) + 2.0 * s.points(1, i) + 3.0 * s.points(2, i) +
                     (s.hasTime() ? 4.0 * s.time_s[static_cast<std::size_t>(i)] : 0.0);
      }
    }
  }
  ReadSuiteResult r;
  for (std::size_t f = 0; f < inputs.size(); ++f) {
    ReadFormatRun run;
    run.name = inputs[f].name;
    run.points = points[f];
    run.checksum = sums[f];
    run.bytes = sizeOnDisk(inputs[f].path);
    run.cpu_s = median(cpu[f]);
    run.wall_s = median(wall[f]);
    run.points_per_s = run.cpu_s > 0.0 ? double(run.points) / run.cpu_s : 0.0;
    run.keyframe_bytes = 20.0 * double(settings.points);
    run.stream_peak_extra_bytes = stream_peak[f];
    run.stream_peak_ratio = stream_peak[f] < 0.0 ? -1.0 : stream_peak[f] / run.keyframe_bytes;
    r.formats.push_back(run);
  }
  for (auto& f : r.formats) f.ratio = r.formats.front().points_per_s > 0 ? f.points_per_s / r.formats.front().points_per_s : 0.0;
  if (own_dir) fs::remove_all(dir);
  r.total_s = wallNow() - t_start;
  return r;
}

}  // namespace rigcal::bench

#include "rigcal/io/sweep_dir.h"

#include "rigcal/io/point_file.h"
#include "rigcal/io/tum_poses.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>

#include "rigcal/core/error.h"

namespace rigcal {
namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& detail) {
  throw Error(ErrorKind::kData, path, detail);
}

bool isScanExtension(std::string ext) {
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".pcd" || ext == ".ply" || ext == ".bin";
}

std::vector<std::string> subfolders(const fs::path& root) {
  std::vector<std::string> out;
  std::error_code ec;
  for (fs::directory_iterator it(root, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code sec;
    if (it->is_directory(sec)) out.push_back(it->path().filename().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string joined(const std::vector<std::string>& v) {
  if (v.empty()) return "(none)";
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

bool parseStampFileName(const std::string& file_name, std::int64_t* stamp_ns) {
  const std::string stem = fs::path(file_name).stem().string();
  if (stem.empty() || stem.size() > 19 || stem.find_first_not_of("0123456789") != std::string::npos) return false;
  const unsigned long long v = std::stoull(stem);
  if (v > static_cast<unsigned long long>(std::numeric_limits<std::int64_t>::max())) return false;
  *stamp_ns = static_cast<std::int64_t>(v);
  return true;
}

SweepListing listSweepDirectory(const std::string& root, const std::vector<std::string>& lidar_names) {
  SweepListing out;
  out.root = root;
  std::error_code ec;
  const fs::file_status st = fs::status(root, ec);
  if (ec && ec != std::errc::no_such_file_or_directory)
    fail(root, "cannot access the sweep directory: " + ec.message());
  if (!fs::exists(st)) fail(root, "sweep directory does not exist (config key `data`)");
  if (!fs::is_directory(st)) fail(root, "expected the sweep directory, found a file (config key `data`)");

  const std::vector<std::string> found = subfolders(root);
  const bool any = std::any_of(lidar_names.begin(), lidar_names.end(), [&](const std::string& n) {
    return std::find(found.begin(), found.end(), n) != found.end();
  });
  if (!lidar_names.empty() && !any)
    fail(root, "none of the lidar folders " + joined(lidar_names) +
                   " exists: is the config's `data` pointing at the right folder? folders found: " + joined(found));

  for (const std::string& name : lidar_names) {
    LidarFiles lidar;
    lidar.name = name;
    const fs::path dir = fs::path(root) / name;
    lidar.dir = dir.string();
    std::error_code dec;
    if (!fs::is_directory(dir, dec))
      fail(lidar.dir, "lidar folder of '" + name + "' is missing; folders found: " + joined(found));
    std::map<std::int64_t, std::string> by_stamp;
    for (fs::directory_iterator it(dir, dec), end; it != end; it.increment(dec)) {
      if (dec) break;
      const fs::path p = it->path();
      const std::string file = p.filename().string();
      if (file.empty() || file[0] == '.' || !isScanExtension(p.extension().string())) {
        out.ignored.push_back(p.string());
        continue;
      }
      std::int64_t stamp = 0;
      if (!parseStampFileName(file, &stamp))
        fail(p.string(), "scan file name expects an integer timestamp in nanoseconds, e.g. "
                         "1700000000123456789.pcd; found '" + file + "'");
      std::error_code fec;
      const fs::file_status fst = fs::status(p, fec);
      if (fec) fail(p.string(), "cannot access the scan file: " + fec.message());
      if (!fs::is_regular_file(fst)) fail(p.string(), "expected a regular scan file");
      if (!std::ifstream(p, std::ios::binary)) fail(p.string(), "scan file cannot be opened (permissions?)");
      const auto [pos, inserted] = by_stamp.emplace(stamp, p.string());
      if (!inserted)
        fail(p.string(), "duplicate stamp " + std::to_string(stamp) + ": also " + pos->second);
    }
    if (dec) fail(lidar.dir, "cannot list the lidar folder: " + dec.message());
    if (by_stamp.empty())
      fail(lidar.dir, "lidar folder of '" + name + "' holds no scan file (<stamp_ns>.pcd|.ply|.bin)");
    for (const auto& [stamp, path] : by_stamp) lidar.files.push_back({stamp, path});
    out.lidars.push_back(std::move(lidar));
  }
  const fs::path poses = fs::path(root) / "poses.txt";
  std::error_code pec;
  if (fs::exists(poses, pec)) out.poses_path = poses.string();
  std::sort(out.ignored.begin(), out.ignored.end());
  return out;
}

std::vector<std::string> writeSweepDirectory(const Capture& capture, const std::string& root) {
  namespace fs = std::filesystem;
  std::vector<std::string> written;
  std::error_code ec;
  for (const LidarRecording& l : capture.lidars) {
    const fs::path dir = fs::path(root) / l.name;
    fs::create_directories(dir, ec);
    if (ec) throw Error(ErrorKind::kData, dir.string(), "cannot create: " + ec.message());
    for (const Scan& scan : l.scans) {
      const std::string path = (dir / (std::to_string(scan.stamp_ns) + ".pcd")).string();
      writePcd(path, scan, PcdEncoding::kBinary);
      written.push_back(path);
    }
  }
  if (!capture.base_poses.empty()) {
    const std::string path = (fs::path(root) / "poses.txt").string();
    writeTumPoses(path, capture.base_poses);
    written.push_back(path);
  }
  return written;
}

}  // namespace rigcal

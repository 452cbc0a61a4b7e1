// The sweep directory of DESIGN.md "Files": one folder per lidar, one scan file per stamp,
// `<root>/<lidar>/<stamp_ns>.pcd|.ply|.bin`, and an optional `<root>/poses.txt` (TUM).
// Listing only: no point file is opened beyond a check that it can be read.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rigcal/core/capture.h"

namespace rigcal {

struct SweepFile {
  std::int64_t stamp_ns = 0;  ///< from the file name [ns]
  std::string path;
};

struct LidarFiles {
  std::string name;
  std::string dir;
  std::vector<SweepFile> files;  ///< sorted by stamp, stamps unique
};

struct SweepListing {
  std::string root;
  std::vector<LidarFiles> lidars;  ///< in the order of the names asked for
  std::string poses_path;          ///< `<root>/poses.txt` when present, else empty
  std::vector<std::string> ignored;  ///< files skipped (other extensions, hidden files)
};

/// Lists the scans of each named lidar below `root`. Throws rigcal::Error (kData) naming the folder or
/// file when: root is missing or not a folder; none of the lidar folders exist (the config's `data`
/// points at the wrong folder: the message lists the folders found); a lidar folder is missing or
/// holds no scan file; a scan file name is not an integer nanosecond stamp; two files share a stamp;
/// a scan file cannot be opened (permissions, broken symlink, symlink loop).
SweepListing listSweepDirectory(const std::string& root, const std::vector<std::string>& lidar_names);

/// The stamp of a scan file name "<digits>.<ext>", or false when the stem is not all digits (or
/// does not fit in int64).
bool parseStampFileName(const std::string& file_name, std::int64_t* stamp_ns);

/// Writes a capture as a sweep directory into `root` (created; must not hold scans already):
/// `<root>/<lidar>/<stamp_ns>.pcd` (binary, with intensity and per-point time where the scans have
/// them) for every scan, and `<root>/poses.txt` of capture.base_poses when there are any. Returns
/// the files written. Throws rigcal::Error (kData) naming the file that cannot be written.
std::vector<std::string> writeSweepDirectory(const Capture& capture, const std::string& root);

}  // namespace rigcal

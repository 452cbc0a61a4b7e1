// Ingest: a config and its sweep directory become the capture the BA needs - every lidar's scans
// read and filtered, keyframes on the base lidar, each other lidar's scans joined to a keyframe,
// and an initial base trajectory (poses.txt, or scan-to-map ICP over the base scans).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "rigcal/core/scan.h"
#include "rigcal/core/se3.h"
#include "rigcal/io/config.h"

namespace rigcal {

/// Progress messages for the command line (the pipeline itself never prints).
using LogFn = std::function<void(const std::string&)>;
/// Cancellation check (true: stop); empty never cancels.
using CancelFn = std::function<bool()>;

struct LidarCapture {
  std::string name;
  std::vector<Scan> scans;              ///< scan per keyframe it joined (deskewed where timed)
  std::vector<int> keyframe;            ///< keyframe index of each scan
  std::int64_t points = 0;              ///< valid points read
  std::int64_t dropped = 0;             ///< dropped as NaN/Inf/zero/out of range
  int files = 0;                        ///< files in its folder
};

struct Capture {
  std::vector<LidarCapture> lidars;     ///< base lidar first, then config order
  std::vector<std::int64_t> keyframe_stamps_ns;
  std::vector<SE3> T_W_B;               ///< initial base pose per keyframe (W = first keyframe)
  std::string trajectory_source;        ///< "poses.txt" or "icp" or "static"
  std::vector<std::string> warnings;
};

/// Reads the capture. Throws rigcal::Error (kConfig / kData) with the offending file or key, and
/// kInterrupted when `cancelled` returns true (polled between scan files and steps).
Capture readCapture(const Config& config, int num_threads, const LogFn& log = {},
                    const CancelFn& cancelled = {});

}  // namespace rigcal

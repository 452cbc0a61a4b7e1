// Keyframes: the recorded capture becomes what the BA needs - keyframes on the base lidar, each
// other lidar's scans joined to a keyframe, and the initial base trajectory (the given poses, or
// scan-to-map ICP over the base scans; rig_odometry.h). In memory only.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "rigcal/core/calibrate_settings.h"
#include "rigcal/core/capture.h"
#include "rigcal/core/scan.h"
#include "rigcal/core/se3.h"

namespace rigcal {

struct KeyframedLidar {
  std::string name;
  std::vector<Scan> scans;              ///< scan per keyframe it joined (deskewed where timed)
  std::vector<int> keyframe;            ///< keyframe index of each scan
  std::optional<SE3> initial_extrinsic; ///< the capture's guess; nullopt = auto
  std::optional<LidarNoiseSettings> noise;  ///< the capture's noise; nullopt = estimate
  std::int64_t points = 0;              ///< valid points read
  std::int64_t dropped = 0;             ///< dropped as NaN/Inf/zero/out of range
  int files = 0;                        ///< scans recorded
};

struct KeyframedCapture {
  std::vector<KeyframedLidar> lidars;   ///< base lidar first, then capture order
  CaptureMode mode = CaptureMode::kSweep;
  std::vector<std::int64_t> keyframe_stamps_ns;
  std::vector<SE3> T_W_B;               ///< initial base pose per keyframe (W = first keyframe)
  std::string trajectory_source;        ///< "poses.txt" or "icp" or "static"
  std::string source;                   ///< Capture::source, for messages
  std::vector<std::string> warnings;
};

/// Keyframes and the initial trajectory of a capture; its scans move into the result. With
/// settings.keyframes.stop_detection.enabled the stops are detected and integrated first
/// (stop_detection.h) and every stop is a keyframe. Throws
/// rigcal::Error (kData) naming the lidar or the poses' source, and kInterrupted when
/// settings.cancelled returns true (polled between steps).
KeyframedCapture keyframeCapture(Capture capture, const CalibrateSettings& settings, const LogFn& log = {});

}  // namespace rigcal

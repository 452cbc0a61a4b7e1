// The in-memory capture (DESIGN.md "Architecture": files -> Capture -> CalibrationResult -> files):
// every lidar's recorded scans with what the config says of the lidar, and the base poses if given.
// io fills it from a config and its sweep directory; a set-up script (C++ or Python) may build it
// directly. The pipeline reads nothing else.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "rigcal/core/cluster.h"
#include "rigcal/core/noise_defaults.h"
#include "rigcal/core/pose_track.h"
#include "rigcal/core/scan.h"
#include "rigcal/core/se3.h"

namespace rigcal {

enum class CaptureMode { kSweep, kStatic };

/// Per-lidar point noise (DESIGN.md "Covariance"): range noise along the ray, angular across it.
struct LidarNoiseSettings {
  double range_sigma_m = kDefaultRangeSigmaM;     ///< s_r [m]
  double angle_sigma_deg = kDefaultAngleSigmaDeg; ///< s_a [deg]
  /// True when range_sigma_m is in (0, 10] and angle_sigma_deg in [0, 10] (the config's ranges);
  /// else false with the field and the value in *why.
  bool isValid(std::string* why = nullptr) const;
};

/// The point-noise model the association weights a lidar's points with: its configured noise, or
/// PointNoiseModel{} (range kDefaultRangeSigmaM, no angular term) when none is configured (then
/// the noise level is estimated at the solution).
inline PointNoiseModel pointNoiseModel(const std::optional<LidarNoiseSettings>& noise) {
  if (!noise) return PointNoiseModel{};
  return PointNoiseModel{noise->range_sigma_m, noise->angle_sigma_deg * M_PI / 180.0};
}

/// One lidar of a capture, as recorded.
struct LidarRecording {
  std::string name;
  /// Every scan in stamp order: points p_L in the lidar frame (already range-filtered by the
  /// reader), per-point time relative to stamp_ns where the recording has it.
  std::vector<Scan> scans;
  /// T_B_L guess; nullopt = estimate it (`auto`). The base lidar's is the identity.
  std::optional<SE3> initial_extrinsic;
  /// Point noise; nullopt = estimate it from the residuals.
  std::optional<LidarNoiseSettings> noise;
  std::string source;            ///< where the scans came from (folder, bag topic), for messages
  std::int64_t points = 0;       ///< valid points read
  std::int64_t dropped = 0;      ///< dropped by the reader (NaN/Inf/zero/out of range)
  int files = 0;                 ///< scans (files, messages) read
};

struct Capture {
  std::vector<LidarRecording> lidars;    ///< the base lidar first
  CaptureMode mode = CaptureMode::kSweep;
  /// Initial base poses T_W_B (poses.txt); empty: rigcal estimates the trajectory.
  std::vector<StampedPose> base_poses;
  std::string base_poses_source;         ///< where base_poses came from, for messages
  /// Poses of a rig frame used only to tell still from moving (stop detection, `poses_topic`);
  /// empty: stop detection uses base_poses. Any frame rigid on the rig: only the size of each
  /// step between scans matters.
  std::vector<StampedPose> motion_poses;
  std::string motion_poses_source;       ///< where motion_poses came from, for messages
  std::string source;                    ///< what the capture was loaded from (config path), for messages
  /// True when the stops of a continuous stop-and-go recording were detected and integrated while
  /// it was read (pipeline/stop_detection.h streamStops): each scan is one stop's integrated scan
  /// and keyframeCapture makes each stop a keyframe without detecting again.
  bool stops_integrated = false;
};

}  // namespace rigcal

// Keyframe selection on the base lidar (pipeline/keyframes.h).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace rigcal {

/// What tells a still base lidar from a moving one in stop detection.
enum class StopMotionSource {
  kAuto,   ///< the given base poses (Capture::base_poses) when there are any, else kLidar
  kPoses,  ///< the given base poses, interpolated at the base scan stamps
  kLidar,  ///< scan-to-scan registration of consecutive base scans (downsampled)
};

/// Stop detection (pipeline/stop_detection.h): one continuous recording of a stop-and-go rotation
/// (scans keep coming while the rig moves between stops) becomes one static keyframe per stop, each
/// lidar's scans over the stop integrated into one scan.
struct StopDetectionSettings {
  bool enabled = false;            ///< off: every scan as recorded (sweep keyframes, per-point time kept)
  StopMotionSource motion = StopMotionSource::kAuto;
  /// Two consecutive base scans are still when the base moved less than this between them [deg] ...
  double still_angle_deg = 0.05;
  double still_distance_m = 0.005; ///< ... and less than this [m]
  /// A base scan belongs to a stop when it is still with both neighbours; a stop is a run of at
  /// least min_scans such scans [scans].
  int min_scans = 3;
  /// Integrate at most this many scans per lidar and stop, the middle ones (0 = all) [scans].
  /// 1: the middle still scan only. The covariance counts every integrated point as an
  /// independent measurement, which repeated scans of one still pose are not (the same beams see
  /// the same surface spots), so integrating n scans makes it about n times too confident; more
  /// than 1 is for patterns that fill their field over time (rosettes).
  int max_scans = 1;
  /// kLidar: the base scans are downsampled to this voxel before registration [m].
  double voxel_m = 0.25;
  /// True when every field is in range; else false with the field and the value in *why.
  bool isValid(std::string* why = nullptr) const;
};

struct KeyframeSettings {
  double angle_deg = 10.0;   ///< a new keyframe after this much base rotation [deg]
  double distance_m = 0.5;   ///< ... or this much base travel [m]
  /// Stop-and-go capture: one keyframe per stop (scans between stops are skipped).
  bool stop_and_go = false;
  double still_angle_deg = 0.2;   ///< consecutive scans closer than this are one stop [deg]
  double still_distance_m = 0.02; ///< ... and closer than this [m]
  /// One continuous stop-and-go recording: detect the stops and integrate each into a keyframe
  /// (before keyframe selection; every stop becomes a keyframe).
  StopDetectionSettings stop_detection;
  /// True when every field is in range; else false with the field and the value in *why.
  bool isValid(std::string* why = nullptr) const;
};


}  // namespace rigcal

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
#include "rigcal/core/pose_track.h"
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
  /// Timed scans of a continuous recording (deskew.h): per scan the per-point times relative to
  /// its keyframe's stamp [s] (empty: nothing to deskew), and the T_B_L they were deskewed with
  /// (nullopt: not yet, an `auto` lidar), so that redeskew can (re)do them through an estimate.
  std::vector<std::vector<float>> deskew_time_s;
  std::optional<SE3> deskew_T_B_L;
};

struct KeyframedCapture {
  std::vector<KeyframedLidar> lidars;   ///< base lidar first, then capture order
  CaptureMode mode = CaptureMode::kSweep;
  std::vector<std::int64_t> keyframe_stamps_ns;
  std::vector<SE3> T_W_B;               ///< initial base pose per keyframe (W = first keyframe)
  std::string trajectory_source;        ///< "poses.txt" or "icp" or "static"
  std::string source;                   ///< Capture::source, for messages
  std::vector<std::string> warnings;
  PoseTrack deskew_track;               ///< the base trajectory the timed scans were deskewed on
};

/// Keyframes and the initial trajectory of a capture; its scans move into the result, timed scans
/// of a continuous recording deskewed to their keyframe's pose (docs/initial-guess.md "Deskew for
/// the BA"; `auto` lidars keep their times for redeskew). With
/// settings.keyframes.stop_detection.enabled the stops are detected and integrated first
/// (stop_detection.h) and every stop is a keyframe. Throws
/// rigcal::Error (kData) naming the lidar or the poses' source, and kInterrupted when
/// settings.cancelled returns true (polled between steps).
KeyframedCapture keyframeCapture(Capture capture, const CalibrateSettings& settings, const LogFn& log = {});

/// Redoes the deskew of every other lidar's timed scans through T_B_L[k] instead of the
/// extrinsic they were deskewed with (points in place, p <- C_new(tau) C_old(tau)^-1 p with
/// C(tau) = T_B_L^-1 T_W_B(t_ref)^-1 T_W_B(tau) T_B_L), for the lidars whose extrinsic moved by
/// at least min_rotation_deg or min_translation_m; lidars not yet deskewed (`auto`) are deskewed
/// through T_B_L[k]. Returns how many lidars were (re)done.
int redeskew(KeyframedCapture* capture, const std::vector<SE3>& T_B_L, double min_rotation_deg,
             double min_translation_m);

}  // namespace rigcal

// Keyframes on the base lidar and the assignment of every other lidar's scans to them
// (DESIGN.md "Time"). Core types only: stamps [ns] and SE3 poses T_W_B.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "rigcal/core/se3.h"
#include "rigcal/core/calibrate_settings.h"
#include "rigcal/core/pose_track.h"

namespace rigcal {

struct Keyframe {
  std::size_t base_scan = 0;     ///< index into the base lidar's scans
  std::int64_t stamp_ns = 0;     ///< the base scan's stamp [ns]
  SE3 T_W_B = SE3::Identity();   ///< base pose at the keyframe
};

/// Picks keyframes among the base scans with poses T_W_B(i) at stamps_ns(i) (increasing).
/// Sweep: the first scan, then every scan whose rotation from the last keyframe reaches
/// angle_deg or whose travel reaches distance_m.
/// Stop-and-go (settings.stop_and_go): consecutive scans closer than still_angle_deg and
/// still_distance_m form a stop; one keyframe per stop (its middle scan). When any stop has two
/// or more scans, single scans between stops are motion and are skipped; otherwise every scan is
/// its own stop.
std::vector<Keyframe> selectKeyframes(const std::vector<std::int64_t>& stamps_ns, const std::vector<SE3>& T_W_B,
                                      const KeyframeSettings& settings);

/// One scan of another lidar joined to a keyframe.
struct ScanAssignment {
  std::size_t scan = 0;          ///< index into that lidar's scans
  std::size_t keyframe = 0;      ///< index into the keyframes
  std::int64_t dt_ns = 0;        ///< scan stamp - keyframe stamp [ns]
  SE3 T_W_B = SE3::Identity();   ///< base pose interpolated at the scan's own stamp
  SE3 T_Bk_B = SE3::Identity();  ///< base motion from the keyframe to the scan stamp: T_W_B(k)^-1 T_W_B(t)
};

struct AssignmentResult {
  std::vector<ScanAssignment> assigned;
  std::vector<std::size_t> unassigned;  ///< scans farther than max_dt_ns from every keyframe or off the track
};

/// Joins each scan (stamps_ns, increasing or not) to the keyframe nearest in time, within
/// max_dt_ns, with the base pose interpolated at the scan stamp from `base` (extrapolated at most
/// max_extrapolation_ns past its ends).
AssignmentResult assignScans(const std::vector<Keyframe>& keyframes, const PoseTrack& base,
                             const std::vector<std::int64_t>& stamps_ns, std::int64_t max_dt_ns,
                             std::int64_t max_extrapolation_ns = 0);

}  // namespace rigcal

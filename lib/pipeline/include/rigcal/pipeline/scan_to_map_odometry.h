// Scan-to-map odometry (DESIGN.md "Initial guess"; docs/initial-guess.md): shared by the base
// trajectory of keyframeCapture (rig_odometry.h) and the per-lidar odometry of the automatic
// initial guess (initial_guess.h). Frames: T_0_i pose of scan i in the frame of scan 0. Units:
// metres, radians inside.
#pragma once

#include <string>
#include <vector>

#include "rigcal/core/calibrate_settings.h"
#include "rigcal/core/scan.h"
#include "rigcal/core/se3.h"
#include "rigcal/core/settings/initial_guess_settings.h"

namespace rigcal {

struct OdometryResult {
  bool ok = false;
  std::vector<SE3> T_0_i;              ///< pose of each registered scan in the frame of scan 0
  std::vector<std::size_t> scan_index; ///< the scan of each entry of T_0_i (every scan unless strided)
  std::vector<double> rmse_m;          ///< ICP rmse of each step (0 for scan 0) [m]
  std::vector<double> inlier_share;    ///< inliers / downsampled points per step (1 for scan 0) [-]
  int failed_scan = -1;                ///< first scan whose ICP failed or slipped (ok == false)
  /// The run ended at a step that no guess registered at its expected angle
  /// (OdometrySettings::expected_step_angle_rad) and, where given, about an axis consistent with
  /// the earlier steps' (expected_step_axis); T_0_i holds the scans before it.
  bool slipped = false;
  std::string message;
};

/// Scan-to-map point-to-plane ICP: T_0_0 = I, each next scan registered to the voxelised map of
/// all previous ones; with settings.max_stride > 1 only the scans about one stride apart
/// (keyframe-only). Each registered scan is downsampled once (icp.source_voxel_m); a scan with
/// per-point times is first motion-compensated to its stamp by the last registered step (constant
/// velocity). Never throws; a failed or slipped step ends the run with ok = false.
///
/// expected_step_axis[i] (optional, like settings.expected_step_angle_rad) is the unit axis of the
/// base's step i-1 -> i in the base frame. The lidar's steps are the base's conjugated by the
/// extrinsic (B = X^-1 A X), so the angle between two steps' axes is the same for the lidar as for
/// the base: a step between consecutive scans that turns by at least kAxisCheckMinStepDeg about
/// an axis whose angle to an earlier such step's differs from the base's by more than
/// kAxisToleranceDeg is not consistent, and is treated as one at the wrong angle. That catches the
/// slip the angle alone cannot see (a step at the right angle about a wrong axis) at the next step,
/// before the rest of the run registers to a map that carries it.
inline constexpr double kAxisCheckMinStepDeg = 5.0;
inline constexpr double kAxisToleranceDeg = 10.0;
OdometryResult scanToMapOdometry(const std::vector<Scan>& scans, const OdometrySettings& settings = {},
                                 const LogFn& log = {}, const std::string& label = "odometry",
                                 const std::vector<Vec3>& expected_step_axis = {});

}  // namespace rigcal

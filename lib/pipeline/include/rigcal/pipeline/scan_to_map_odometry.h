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
  /// (OdometrySettings::expected_step_angle_rad); T_0_i holds the scans before it.
  bool slipped = false;
  std::string message;
};

/// Scan-to-map point-to-plane ICP: T_0_0 = I, each next scan registered to the voxelised map of
/// all previous ones; with settings.max_stride > 1 only the scans about one stride apart
/// (keyframe-only). Each registered scan is downsampled once (icp.source_voxel_m); a scan with
/// per-point times is first motion-compensated to its stamp by the last registered step (constant
/// velocity). Never throws; a failed or slipped step ends the run with ok = false.
OdometryResult scanToMapOdometry(const std::vector<Scan>& scans, const OdometrySettings& settings = {},
                                 const LogFn& log = {}, const std::string& label = "odometry");

}  // namespace rigcal

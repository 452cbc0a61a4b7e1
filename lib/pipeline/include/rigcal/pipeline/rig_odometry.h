// The initial base trajectory (DESIGN.md "Initial guess"; docs/initial-guess.md "Initial
// trajectory"): scan-to-map ICP over the base lidar's scans, and where the base alone cannot
// connect them (a small-FoV base with a gap between two stops, so a scan shares too little with
// the map of the earlier ones) a rig scan-to-map odometry: each base scan merged with the
// nearest-in-time scan of every other lidar, placed in the base frame by the initial extrinsics,
// registered to the merged map of the earlier ones. The wider merged field overlaps across the gap.
//
// Frames: scan i of lidar k is placed in the base frame of its base scan by T_B_Lk (DESIGN.md);
// poses T_0_i are of the base frame at scan i in the frame of base scan 0. Units: metres, radians
// inside, degrees in settings named _deg.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "rigcal/core/scan.h"
#include "rigcal/core/calibrate_settings.h"
#include "rigcal/core/se3.h"
#include "rigcal/pipeline/capture.h"
#include "rigcal/pipeline/initial_guess.h"

namespace rigcal {

/// Scans of every lidar (index 0 the base) and the extrinsics that place them: scan_sets[k] in time
/// order (any stamps), T_B_L[k] (T_B_L[0] ignored, the identity).
struct RigScans {
  std::vector<std::vector<Scan>> scan_sets;
  std::vector<SE3> T_B_L;
};

/// One merged scan per base scan: the base points, then each other lidar's nearest scan within
/// the pair window, mapped by T_B_Lk; stamp_ns that of the base scan, no intensity/time/labels.
std::vector<Scan> mergeRigScans(const RigScans& rig, const RigOdometrySettings& settings = {});

/// The search candidates as motions relative to the previous pose (rotation about the base z axis);
/// direction +1 / -1 keeps only the angles of that sign, 0 all.
std::vector<SE3> yawCandidates(const std::vector<double>& yaw_deg, int direction = 0);

/// The turning direction of a trajectory about the base z axis: +1 / -1 when at least twice as
/// many of its steps turn by more than 1 deg that way as the other, else 0.
int turnDirection(const std::vector<SE3>& T_0_i);

/// True when the base odometry registered every step with at least min_share of its points.
bool odometryConnected(const OdometryResult& odometry, double min_share);

/// The pose of every scan from an odometry that registered only some of them (scan_index):
/// interpolated on SE(3) between the registered ones; empty when their stamps do not increase
/// or a scan lies outside them.
std::vector<SE3> posesAtEveryScan(const OdometryResult& odometry, const std::vector<Scan>& scans);

/// Scan-to-map odometry over the merged rig scans (scanToMapOdometry with the yaw search and the
/// rig inlier floor). ok = false with the failing step in message.
OdometryResult rigScanToMapOdometry(const RigScans& rig, const RigOdometrySettings& settings = {},
                                    const LogFn& log = {});

struct InitialTrajectory {
  bool ok = false;
  std::vector<SE3> T_0_i;          ///< base pose per base scan, frame of base scan 0
  std::string source;              ///< "icp" (base alone) or "rig icp" (all lidars)
  OdometryResult base;             ///< the base-only run (always made)
  std::vector<SE3> base_poses;     ///< its pose at every base scan (interpolated between registered ones)
  OdometryResult rig;              ///< the rig run (made when the base alone did not connect)
  double base_min_inlier_share = 0.0;  ///< smallest step share of the base run [-]
  std::string message;             ///< why not ok, or why the base run was doubted (empty: it was not)
};

/// The base odometry (keyframe-only: settings.max_scan_stride and odometry.stride_*); when it fails or a step falls below min_base_inlier_share, and every other
/// lidar has an initial extrinsic (T_B_L[k] set for k >= 1), the rig odometry. Where the rig
/// odometry cannot run (an `auto` lidar) or fails, a base run that registered every scan is kept
/// (source "icp", the reason in message); ok = false only when neither registered every scan.
/// Never throws.
InitialTrajectory initialTrajectory(const std::vector<std::vector<Scan>>& scan_sets,
                                    const std::vector<std::optional<SE3>>& T_B_L,
                                    const RigOdometrySettings& settings = {}, const LogFn& log = {});

}  // namespace rigcal

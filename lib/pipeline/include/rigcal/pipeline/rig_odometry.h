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
#include "rigcal/core/se3.h"
#include "rigcal/pipeline/capture.h"
#include "rigcal/pipeline/initial_guess.h"

namespace rigcal {

struct RigOdometrySettings {
  /// Scan-to-map ICP of both odometries (initial_guess.h defaults: point-to-plane, 1 m gate
  /// shrinking to 3 x rmse, at least 0.1 m, 0.1 m voxels).
  OdometrySettings odometry;
  /// A base-only step registering less than this share of its (downsampled) points is not
  /// connected to the map: the base odometry is rejected and the rig odometry runs [-].
  double min_base_inlier_share = 0.5;
  /// The rig odometry fails on a step below this share (after the search) [-].
  double min_rig_inlier_share = 0.3;
  /// Where the constant-velocity prediction and the previous pose register less than half of a
  /// merged scan (an irregular stop, a gap), rotations by these angles about the base z axis
  /// applied to the previous pose are tried as well; the largest inlier share wins [deg].
  /// Every 5 deg: from a candidate 2.5 deg off, points at 30 m start 1.3 m off, about the ICP's
  /// 1 m gate; at 10 deg the 45 deg gap of the gap capture was missed.
  std::vector<double> search_yaw_deg = [] {
    std::vector<double> v;
    for (int a = -120; a <= 120; a += 5)
      if (a != 0) v.push_back(a);
    return v;
  }();
  /// +1 / -1: the sweep turns one way about the base z axis, so only search_yaw_deg of that sign
  /// are tried; 0: both. initialTrajectory sets it from the base-only run (turnDirection), whose step rotations
  /// are good even where its translations slide (narrow field: one facade and the ground). Across
  /// a gap a backward candidate lays the scan inside the mapped sector, where the ground alone
  /// matches about as many points as the true, half-overlapping placement [-].
  int turn_direction = 0;
  /// Another lidar's scan joins a base scan when their stamps differ by at most this, and by at
  /// most half the smallest base scan spacing [s].
  double max_pair_dt_s = 0.5;
};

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

/// Scan-to-map odometry over the merged rig scans (scanToMapOdometry with the yaw search and the
/// rig inlier floor). ok = false with the failing step in message.
OdometryResult rigScanToMapOdometry(const RigScans& rig, const RigOdometrySettings& settings = {},
                                    const LogFn& log = {});

struct InitialTrajectory {
  bool ok = false;
  std::vector<SE3> T_0_i;          ///< base pose per base scan, frame of base scan 0
  std::string source;              ///< "icp" (base alone) or "rig icp" (all lidars)
  OdometryResult base;             ///< the base-only run (always made)
  OdometryResult rig;              ///< the rig run (made when the base alone did not connect)
  double base_min_inlier_share = 0.0;  ///< smallest step share of the base run [-]
  std::string message;             ///< why not ok, or why the base run was doubted (empty: it was not)
};

/// The base odometry; when it fails or a step falls below min_base_inlier_share, and every other
/// lidar has an initial extrinsic (T_B_L[k] set for k >= 1), the rig odometry. Where the rig
/// odometry cannot run (an `auto` lidar) or fails, a base run that registered every scan is kept
/// (source "icp", the reason in message); ok = false only when neither registered every scan.
/// Never throws.
InitialTrajectory initialTrajectory(const std::vector<std::vector<Scan>>& scan_sets,
                                    const std::vector<std::optional<SE3>>& T_B_L,
                                    const RigOdometrySettings& settings = {}, const LogFn& log = {});

}  // namespace rigcal

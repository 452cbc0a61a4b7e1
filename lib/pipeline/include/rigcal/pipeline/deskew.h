// Deskew (DESIGN.md "Time"): a continuous sweep moves the lidar while it scans, so a point taken at
// time tau sits in the lidar frame of tau, not of the scan stamp. With the base trajectory
// T_W_B(t) (interpolated on SE(3)) and the extrinsic T_B_L, the lidar pose is
// T_W_L(t) = T_W_B(t) T_B_L, and each point moves into the lidar frame at the reference time:
//     p_ref = T_W_L(t_ref)^-1 T_W_L(tau) p,   tau = stamp + time_s.
#pragma once

#include <cstdint>

#include "rigcal/core/scan.h"
#include "rigcal/core/se3.h"
#include "rigcal/pipeline/keyframes.h"

namespace rigcal {

struct DeskewResult {
  /// The deskewed scan: stamp = t_ref, no per-point time (deskewing it again is a no-op), points
  /// whose time lies off the track dropped.
  Scan scan;
  bool applied = false;          ///< false when the scan has no per-point time (scan copied unchanged)
  std::size_t dropped = 0;       ///< points whose time lies off the track (beyond the extrapolation margin)
  double max_shift_m = 0.0;      ///< the largest point displacement [m]
};

/// Deskews `scan` to the lidar pose at t_ref_ns. Per-point time is relative to scan.stamp_ns.
DeskewResult deskew(const Scan& scan, const PoseTrack& base, const SE3& T_B_L, std::int64_t t_ref_ns,
                    std::int64_t max_extrapolation_ns = 0);

}  // namespace rigcal

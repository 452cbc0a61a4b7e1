// Map quality: how crisp is the merged map of every lidar's points at a set of extrinsics on the
// result's poses? Real captures have no survey truth, so this is their accuracy measure
// (docs/algorithms.md "Map quality"). Two numbers, both computed on every valid point of every
// (keyframe, lidar) scan, in memory:
// - shared-plane thickness: the points in world-aligned cubes of plane_voxel_m; a cube counts when
//   at least two lidars each put min_points_per_lidar points in it and all its points together form
//   a plane (lambda_3 / lambda_2 < plane_threshold, eigenvalues of their scatter); its thickness is
//   sqrt(lambda_3), the RMS distance of the points to their plane. Median and RMS over the cubes.
//   Misaligned lidars make shared planes thick (or, beyond the threshold, drop them).
// - occupied cells: world-aligned cubes of cell_m holding at least one point. A displaced scan or
//   group of keyframes draws ghost walls, which occupy extra cells.
#pragma once

#include <vector>

#include "rigcal/core/calibration_result.h"
#include "rigcal/core/se3.h"
#include "rigcal/core/settings/map_quality_settings.h"
#include "rigcal/pipeline/capture.h"

namespace rigcal {

/// The map quality of the capture at base poses T_W_B (per keyframe) and extrinsics T_B_L (per
/// lidar, capture order); `extrinsics` labels the entry.
MapQuality mapQuality(const KeyframedCapture& capture, const std::vector<SE3>& T_W_B, const std::vector<SE3>& T_B_L,
                      const MapQualitySettings& settings, const std::string& extrinsics);

}  // namespace rigcal

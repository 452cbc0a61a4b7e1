// OUT/merged_before.pcd / merged_after.pcd: the merged map (core/merged_cloud.h) as PCD.
#pragma once

#include <string>

#include "rigcal/core/merged_cloud.h"

namespace rigcal::io {

/// Writes PCD v0.7 DATA binary with fields x y z intensity (float32) and lidar (int32, the index
/// into lidar_names, which the header lists in a comment line `# lidars: name0 name1 ...`).
/// Throws rigcal::Error (kData) when the cloud is inconsistent or the file cannot be written.
void writeMergedPcd(const std::string& path, const MergedClouds& cloud);

}  // namespace rigcal::io

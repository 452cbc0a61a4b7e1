// A reference calibration for `rigcal calibrate --reference FILE`: the extrinsics of another run
// or tool, compared with the result by the map quality on the result's poses.
#pragma once

#include <map>
#include <string>

#include "rigcal/core/se3.h"

namespace rigcal::io {

struct ReferenceExtrinsics {
  std::string base_lidar;             ///< the file's base_lidar ("" when it has none)
  std::map<std::string, SE3> T_base_lidar;  ///< by lidar name
};

/// Reads `lidars.<name>` of a results.yaml-like file (rigcal's results.yaml, a factory
/// calibration, another tool's result converted to it): per lidar `T_base_lidar` (a rigid 4x4),
/// else `translation_m` [m] with `rpy_deg` [deg, intrinsic Z-Y-X]. Other keys are ignored. Throws
/// rigcal::Error (kData) naming the file, line and key when a lidar has neither or a value is bad.
ReferenceExtrinsics readReferenceExtrinsics(const std::string& path);

}  // namespace rigcal::io

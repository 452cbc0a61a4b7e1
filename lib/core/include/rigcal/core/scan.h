// One lidar scan as the core sees it: points in the lidar's own frame with optional per-point data.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace rigcal {

struct Scan {
  std::int64_t stamp_ns = 0;          ///< scan timestamp [ns]
  Eigen::Matrix3Xf points;            ///< points p_L in the lidar frame [m] (float: storage only)
  std::vector<float> intensity;       ///< per point, or empty
  std::vector<float> time_s;          ///< per-point time relative to stamp_ns [s], or empty
  std::vector<std::int32_t> label;    ///< per-point plane_id from the simulator (-1 none), or empty

  std::size_t size() const { return static_cast<std::size_t>(points.cols()); }
  bool hasTime() const { return !time_s.empty(); }
  bool hasLabels() const { return !label.empty(); }
};

}  // namespace rigcal

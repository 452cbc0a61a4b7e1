// The merged map of a calibration, for the report images and OUT/merged_before.pcd /
// merged_after.pcd: every (keyframe, lidar) scan mapped into the world with one state,
// p_W = T_W_B(j) * T_B_Lk * p_Lk (DESIGN.md "Conventions"), with the lidar of each point.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace rigcal {

struct MergedClouds {
  Eigen::Matrix3Xf points_W;              ///< points in the world frame W [m]
  std::vector<float> intensity;           ///< per point, or empty (written as 0)
  std::vector<std::int32_t> lidar;        ///< per point: index into lidar_names (required)
  std::vector<std::string> lidar_names;   ///< names in CalibrationResult::lidars order

  std::size_t size() const { return static_cast<std::size_t>(points_W.cols()); }
  /// Appends the points of one scan (already in W). Each call reallocates points_W: for a whole sweep
  /// size points_W, intensity and lidar once and fill them instead.
  void append(const Eigen::Matrix3Xf& p_W, std::int32_t lidar_index, const std::vector<float>& point_intensity = {});
  /// "" when consistent, else what is wrong (sizes, lidar index out of range).
  std::string check() const;
};

}  // namespace rigcal

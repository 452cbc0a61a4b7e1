#include "rigcal/core/merged_cloud.h"

namespace rigcal {

void MergedClouds::append(const Eigen::Matrix3Xf& p_W, std::int32_t lidar_index,
                          const std::vector<float>& point_intensity) {
  const auto n0 = static_cast<std::size_t>(points_W.cols());
  const auto added = static_cast<std::size_t>(p_W.cols());
  points_W.conservativeResize(3, static_cast<Eigen::Index>(n0 + added));
  points_W.rightCols(p_W.cols()) = p_W;
  lidar.insert(lidar.end(), added, lidar_index);
  if (intensity.empty() && point_intensity.empty()) return;
  intensity.resize(n0, 0.0f);  // a part without intensity reads as 0
  intensity.insert(intensity.end(), point_intensity.begin(), point_intensity.end());
  intensity.resize(n0 + added, 0.0f);
}

std::string MergedClouds::check() const {
  if (lidar.size() != size()) {
    return "lidar has " + std::to_string(lidar.size()) + " entries for " + std::to_string(size()) + " points";
  }
  if (!intensity.empty() && intensity.size() != size()) {
    return "intensity has " + std::to_string(intensity.size()) + " entries for " + std::to_string(size()) + " points";
  }
  for (const std::int32_t k : lidar) {
    if (k < 0 || k >= static_cast<std::int32_t>(lidar_names.size())) {
      return "lidar index " + std::to_string(k) + " outside the " + std::to_string(lidar_names.size()) + " lidar names";
    }
  }
  return "";
}

}  // namespace rigcal

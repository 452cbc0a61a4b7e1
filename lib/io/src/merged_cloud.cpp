#include "rigcal/io/merged_cloud.h"

#include <cstring>
#include <fstream>

#include "rigcal/core/error.h"

namespace rigcal::io {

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

void writeMergedPcd(const std::string& path, const MergedClouds& cloud) {
  const std::string problem = cloud.check();
  if (!problem.empty()) throw Error(ErrorKind::kData, path, "inconsistent merged cloud: " + problem);
  std::ofstream out(path, std::ios::binary);
  std::string names;
  for (const std::string& n : cloud.lidar_names) names += " " + n;
  const std::size_t n = cloud.size();
  out << "# .PCD v0.7 - rigcal merged map (world frame W, metres); lidar = index into the list below\n"
      << "# lidars:" << names << "\n"
      << "VERSION 0.7\nFIELDS x y z intensity lidar\nSIZE 4 4 4 4 4\nTYPE F F F F I\nCOUNT 1 1 1 1 1\n"
      << "WIDTH " << n << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << n << "\nDATA binary\n";
  std::vector<char> body(n * 20);
  for (std::size_t i = 0; i < n; ++i) {
    const float v[4] = {cloud.points_W(0, static_cast<Eigen::Index>(i)), cloud.points_W(1, static_cast<Eigen::Index>(i)),
                        cloud.points_W(2, static_cast<Eigen::Index>(i)),
                        cloud.intensity.empty() ? 0.0f : cloud.intensity[i]};
    std::memcpy(body.data() + i * 20, v, 16);
    std::memcpy(body.data() + i * 20 + 16, &cloud.lidar[i], 4);
  }
  out.write(body.data(), static_cast<std::streamsize>(body.size()));
  out.close();
  if (!out) throw Error(ErrorKind::kData, path, "cannot write the merged point cloud");
}

}  // namespace rigcal::io

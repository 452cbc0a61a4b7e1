#include "rigcal/io/merged_cloud.h"

#include <cstring>
#include <fstream>

#include "rigcal/core/error.h"

namespace rigcal::io {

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

#include "rigcal/io/point_file_write.h"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <vector>

namespace rigcal::io {

bool writeSweepPcd(const std::string& path, const Scan& scan, std::string* error) {
  const std::size_t n = scan.size();
  const std::string header =
      "# .PCD v0.7 - Point Cloud Data file format\n"
      "VERSION 0.7\n"
      "FIELDS x y z intensity t plane_id\n"
      "SIZE 4 4 4 4 4 4\n"
      "TYPE F F F F F I\n"
      "COUNT 1 1 1 1 1 1\n"
      "WIDTH " + std::to_string(n) + "\n"
      "HEIGHT 1\n"
      "VIEWPOINT 0 0 0 1 0 0 0\n"
      "POINTS " + std::to_string(n) + "\n"
      "DATA binary\n";
  constexpr std::size_t kStride = 24;
  std::vector<char> body(n * kStride);
  for (std::size_t i = 0; i < n; ++i) {
    const float values[5] = {scan.points(0, static_cast<Eigen::Index>(i)),
                             scan.points(1, static_cast<Eigen::Index>(i)),
                             scan.points(2, static_cast<Eigen::Index>(i)),
                             scan.intensity.empty() ? 0.0f : scan.intensity[i],
                             scan.time_s.empty() ? 0.0f : scan.time_s[i]};
    const std::int32_t label = scan.label.empty() ? -1 : scan.label[i];
    char* p = body.data() + i * kStride;
    std::memcpy(p, values, sizeof(values));  // PCD binary is the host's little-endian layout
    std::memcpy(p + sizeof(values), &label, sizeof(label));
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) {
    if (error) *error = path + ": cannot open for writing";
    return false;
  }
  out.write(header.data(), static_cast<std::streamsize>(header.size()));
  out.write(body.data(), static_cast<std::streamsize>(body.size()));
  out.close();
  if (!out) {
    if (error) *error = path + ": write failed";
    return false;
  }
  return true;
}

}  // namespace rigcal::io

#include "rigcal/pipeline/map_quality.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace rigcal {

namespace {

// Cube index of a coordinate, packed 21 bits per axis (+-2^20 cubes: +-105 km at 0.1 m).
std::uint64_t cubeKey(const Vec3& p, double edge) {
  std::uint64_t key = 0;
  for (int a = 0; a < 3; ++a) {
    const double c = std::floor(p(a) / edge);
    const std::int64_t i = static_cast<std::int64_t>(std::clamp(c, -1048576.0, 1048575.0)) + 1048576;
    key = (key << 21) | static_cast<std::uint64_t>(i);
  }
  return key;
}

Vec3 cubeCentre(std::uint64_t key, double edge) {
  Vec3 c;
  for (int a = 2; a >= 0; --a) {
    c(a) = (static_cast<double>(static_cast<std::int64_t>(key & 0x1fffff) - 1048576) + 0.5) * edge;
    key >>= 21;
  }
  return c;
}

struct Cube {
  Vec3 centre = Vec3::Zero();
  Mat3 P = Mat3::Zero();  ///< sum q q^T of q = p - centre
  Vec3 v = Vec3::Zero();  ///< sum q
  double N = 0.0;
};

}  // namespace

MapQuality mapQuality(const KeyframedCapture& capture, const std::vector<SE3>& T_W_B, const std::vector<SE3>& T_B_L,
                      const MapQualitySettings& s, const std::string& extrinsics) {
  MapQuality q;
  q.extrinsics = extrinsics;
  const int K = static_cast<int>(capture.lidars.size());
  std::size_t total = 0;
  for (const auto& l : capture.lidars)
    for (const auto& scan : l.scans) total += scan.size();
  std::vector<std::uint64_t> cells;
  cells.reserve(total);
  std::unordered_map<std::uint64_t, int> cube_of;
  cube_of.reserve(total / 16 + 1);
  std::vector<Cube> cubes;
  std::vector<int> counts;  // cube * K + lidar
  for (int k = 0; k < K; ++k) {
    const auto& l = capture.lidars[static_cast<std::size_t>(k)];
    for (std::size_t i = 0; i < l.scans.size(); ++i) {
      const SE3 G = T_W_B[static_cast<std::size_t>(l.keyframe[i])] * T_B_L[static_cast<std::size_t>(k)];
      const auto& pts = l.scans[i].points;
      std::uint64_t last_key = ~std::uint64_t{0};
      int last = -1;  // consecutive points mostly share a cube: skip the hash for them
      for (Eigen::Index c = 0; c < pts.cols(); ++c) {
        const Vec3 p = G * pts.col(c).cast<double>();
        cells.push_back(cubeKey(p, s.cell_m));
        const std::uint64_t key = cubeKey(p, s.plane_voxel_m);
        if (key != last_key) {
          const auto [it, added] = cube_of.try_emplace(key, static_cast<int>(cubes.size()));
          if (added) {
            cubes.emplace_back();
            cubes.back().centre = cubeCentre(key, s.plane_voxel_m);
            counts.resize(counts.size() + static_cast<std::size_t>(K), 0);
          }
          last_key = key;
          last = it->second;
        }
        Cube& cube = cubes[static_cast<std::size_t>(last)];
        const Vec3 d = p - cube.centre;
        cube.P += d * d.transpose();
        cube.v += d;
        cube.N += 1.0;
        ++counts[static_cast<std::size_t>(last) * static_cast<std::size_t>(K) + static_cast<std::size_t>(k)];
      }
    }
  }
  std::sort(cells.begin(), cells.end());
  q.occupied_cells = static_cast<std::int64_t>(std::unique(cells.begin(), cells.end()) - cells.begin());

  std::vector<double> thickness;
  for (std::size_t c = 0; c < cubes.size(); ++c) {
    int seen = 0;
    for (int k = 0; k < K; ++k) seen += counts[c * static_cast<std::size_t>(K) + static_cast<std::size_t>(k)] >= s.min_points_per_lidar;
    if (seen < 2) continue;
    const Cube& cube = cubes[c];
    const Vec3 m = cube.v / cube.N;
    const Mat3 A = cube.P / cube.N - m * m.transpose();
    const Vec3 ev = Eigen::SelfAdjointEigenSolver<Mat3>(A, Eigen::EigenvaluesOnly).eigenvalues();
    if (!(ev(0) < s.plane_threshold * ev(1))) continue;
    thickness.push_back(std::sqrt(std::max(0.0, ev(0))));
  }
  q.planes = static_cast<int>(thickness.size());
  if (!thickness.empty()) {
    double ss = 0.0;
    for (double t : thickness) ss += t * t;
    q.rms_thickness_m = std::sqrt(ss / static_cast<double>(thickness.size()));
    const std::size_t mid = thickness.size() / 2;
    std::nth_element(thickness.begin(), thickness.begin() + static_cast<std::ptrdiff_t>(mid), thickness.end());
    double median = thickness[mid];
    if (thickness.size() % 2 == 0) {
      median = 0.5 * (median + *std::max_element(thickness.begin(), thickness.begin() + static_cast<std::ptrdiff_t>(mid)));
    }
    q.median_thickness_m = median;
  }
  return q;
}

}  // namespace rigcal

// The shared-plane search behind the report's zoom images (io/report.h thickestSharedPlanes).
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "rigcal/io/report.h"

namespace rigcal::io {

namespace {

struct PlaneFit {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  double lambda_min = 0.0, lambda_mid = 0.0;  // eigenvalues of the covariance [m^2]
};

// Covariance eigen-decomposition of the points (centred in double first for accuracy).
PlaneFit fitPlane(const Eigen::Matrix3Xf& points, const std::vector<int>& index) {
  PlaneFit f;
  if (index.size() < 3) return f;
  for (const int i : index) f.centre += points.col(i).cast<double>();
  f.centre /= static_cast<double>(index.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const int i : index) {
    const Eigen::Vector3d d = points.col(i).cast<double>() - f.centre;
    cov += d * d.transpose();
  }
  cov /= static_cast<double>(index.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);  // ascending eigenvalues
  f.normal = eig.eigenvectors().col(0);
  f.axis = eig.eigenvectors().col(2);
  f.lambda_min = std::max(0.0, eig.eigenvalues()(0));
  f.lambda_mid = std::max(0.0, eig.eigenvalues()(1));
  return f;
}

// The grid is offset by an irrational fraction of a voxel so that walls at round coordinates (rooms,
// simulated scenes) do not lie on voxel faces and get cut in half.
std::int64_t voxelKey(const Eigen::Vector3f& p, double size) {
  constexpr double kOffset = 0.381966;  // 2 - golden ratio [voxels]
  const auto cell = [size](float v) {
    return static_cast<std::int64_t>(std::floor(v / size + kOffset)) + (1 << 20);
  };
  return (cell(p.x()) << 42) | (cell(p.y()) << 21) | cell(p.z());
}

}  // namespace

std::vector<SharedPlane> thickestSharedPlanes(const MergedClouds& before, const MergedClouds& after,
                                              const ReportSettings& settings) {
  std::vector<SharedPlane> planes;
  if (after.size() == 0 || settings.zoom_planes <= 0 || !after.check().empty()) return planes;
  const bool same_points = before.size() == after.size() && before.check().empty();
  std::unordered_map<std::int64_t, std::vector<int>> voxels_after, voxels_before;
  for (int i = 0; i < static_cast<int>(after.size()); ++i) {
    voxels_after[voxelKey(after.points_W.col(i), settings.plane_voxel_m)].push_back(i);
  }
  if (!same_points) {
    for (int i = 0; i < static_cast<int>(before.size()); ++i) {
      voxels_before[voxelKey(before.points_W.col(i), settings.plane_voxel_m)].push_back(i);
    }
  }
  const std::size_t lidar_count = after.lidar_names.size();
  std::vector<SharedPlane> candidates;
  for (const auto& [key, index] : voxels_after) {
    std::vector<int> per_lidar(lidar_count, 0);
    for (const int i : index) ++per_lidar[static_cast<std::size_t>(after.lidar[static_cast<std::size_t>(i)])];
    SharedPlane p;
    for (std::size_t k = 0; k < lidar_count; ++k) {
      if (per_lidar[k] >= settings.min_points_per_lidar) p.lidars.push_back(after.lidar_names[k]);
    }
    if (p.lidars.size() < 2) continue;
    const PlaneFit fa = fitPlane(after.points_W, index);
    if (fa.lambda_mid <= 0 || std::sqrt(fa.lambda_min / fa.lambda_mid) > settings.max_plane_ratio) continue;
    const std::vector<int>* before_index = &index;
    if (!same_points) {
      const auto it = voxels_before.find(key);
      if (it == voxels_before.end() || it->second.size() < 3) continue;
      before_index = &it->second;
    }
    const PlaneFit fb = fitPlane(before.points_W, *before_index);
    p.centre_W = fa.centre;
    p.normal_W = fa.normal;
    p.axis_W = fa.axis;
    p.centre_before_W = fb.centre;
    p.normal_before_W = fb.normal;
    p.axis_before_W = fb.axis;
    p.half_extent_m = 0.5 * settings.plane_voxel_m;
    p.thickness_after_m = std::sqrt(fa.lambda_min);
    p.thickness_before_m = std::sqrt(fb.lambda_min);
    candidates.push_back(p);
  }
  // Thickest first; ties (and the hash order) broken by position so the choice is deterministic.
  std::sort(candidates.begin(), candidates.end(), [](const SharedPlane& a, const SharedPlane& b) {
    if (a.thickness_after_m != b.thickness_after_m) return a.thickness_after_m > b.thickness_after_m;
    return std::lexicographical_compare(a.centre_W.data(), a.centre_W.data() + 3, b.centre_W.data(),
                                        b.centre_W.data() + 3);
  });
  for (const SharedPlane& c : candidates) {
    bool far = true;
    for (const SharedPlane& p : planes) far = far && (p.centre_W - c.centre_W).norm() >= 2.0 * settings.plane_voxel_m;
    if (far) planes.push_back(c);
    if (static_cast<int>(planes.size()) >= settings.zoom_planes) break;
  }
  return planes;
}

}  // namespace rigcal::io

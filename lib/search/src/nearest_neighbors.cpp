#include "rigcal/search/nearest_neighbors.h"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>

namespace rigcal {

struct NearestNeighbors::Impl {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud{new pcl::PointCloud<pcl::PointXYZ>};
  std::vector<int> original_index;  ///< cloud point -> column of the input
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;

  template <typename Matrix>
  void build(const Matrix& points) {
    cloud->reserve(static_cast<std::size_t>(points.cols()));
    original_index.reserve(static_cast<std::size_t>(points.cols()));
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
      if (!points.col(i).allFinite()) continue;
      cloud->push_back(pcl::PointXYZ(static_cast<float>(points(0, i)), static_cast<float>(points(1, i)),
                                     static_cast<float>(points(2, i))));
      original_index.push_back(static_cast<int>(i));
    }
    if (!cloud->empty()) tree.setInputCloud(cloud);
  }

  std::vector<Neighbor> convert(const std::vector<int>& idx, const std::vector<float>& d2, int n) const {
    std::vector<Neighbor> out;
    out.reserve(static_cast<std::size_t>(std::max(n, 0)));
    for (int i = 0; i < n; ++i) {
      out.push_back({original_index[static_cast<std::size_t>(idx[static_cast<std::size_t>(i)])],
                     static_cast<double>(d2[static_cast<std::size_t>(i)])});
    }
    return out;
  }
};

NearestNeighbors::NearestNeighbors(const Eigen::Matrix3Xf& points) : impl_(std::make_unique<Impl>()) {
  impl_->build(points);
}
NearestNeighbors::NearestNeighbors(const Eigen::Matrix3Xd& points) : impl_(std::make_unique<Impl>()) {
  impl_->build(points);
}
NearestNeighbors::~NearestNeighbors() = default;
NearestNeighbors::NearestNeighbors(NearestNeighbors&&) noexcept = default;
NearestNeighbors& NearestNeighbors::operator=(NearestNeighbors&&) noexcept = default;

std::size_t NearestNeighbors::size() const { return impl_->cloud->size(); }

std::vector<Neighbor> NearestNeighbors::knn(const Eigen::Vector3d& q, int k) const {
  if (impl_->cloud->empty() || k <= 0 || !q.allFinite()) return {};
  const pcl::PointXYZ p(static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z()));
  std::vector<int> idx(static_cast<std::size_t>(k));
  std::vector<float> d2(static_cast<std::size_t>(k));
  const int n = impl_->tree.nearestKSearch(p, k, idx, d2);
  return impl_->convert(idx, d2, n);
}

Neighbor NearestNeighbors::nearest(const Eigen::Vector3d& q, double max_distance) const {
  const std::vector<Neighbor> one = knn(q, 1);
  if (one.empty() || one[0].squared_distance > max_distance * max_distance) return {};
  return one[0];
}

std::vector<Neighbor> NearestNeighbors::radius(const Eigen::Vector3d& q, double r, int max_results) const {
  if (impl_->cloud->empty() || !(r > 0.0) || !q.allFinite()) return {};
  const pcl::PointXYZ p(static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z()));
  std::vector<int> idx;
  std::vector<float> d2;
  const int n = impl_->tree.radiusSearch(p, r, idx, d2, static_cast<unsigned int>(std::max(max_results, 0)));
  return impl_->convert(idx, d2, n);
}

}  // namespace rigcal

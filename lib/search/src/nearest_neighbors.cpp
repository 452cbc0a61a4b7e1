#include "rigcal/search/nearest_neighbors.h"

// FLANN's single k-d tree, searched one query at a time through findNeighbors: the same tree
// (15 points per leaf), result sets and float distances as PCL's KdTreeFLANN, so knn and radius
// answer exactly as it did, without its copy of the cloud and FLANN's batch wrappers. nearest()
// with a gate is a bounded search that prunes every branch beyond the gate
// (tests/benchmarks/bench_nearest_neighbors.cpp).
#include <flann/algorithms/dist.h>
#include <flann/algorithms/kdtree_single_index.h>
#include <flann/util/result_set.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace rigcal {
namespace {

using Index = flann::KDTreeSingleIndex<flann::L2_Simple<float>>;

constexpr int kPointsPerLeaf = 15;
// FLANN switches from its sorted-array to its heap result set above this many neighbours
// (KNN_HEAP_THRESHOLD); kept so large k answers exactly as the batch search would.
constexpr int kHeapThreshold = 250;

}  // namespace

struct NearestNeighbors::Impl {
  std::vector<float> xyz;           ///< finite points, row-major n x 3
  std::vector<int> original_index;  ///< tree point -> column of the input
  std::unique_ptr<Index> tree;
  flann::SearchParams exact{-1, 0.0f, true};  ///< unlimited checks, no approximation, sorted

  template <typename Matrix>
  void build(const Matrix& points) {
    xyz.reserve(3 * static_cast<std::size_t>(points.cols()));
    original_index.reserve(static_cast<std::size_t>(points.cols()));
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
      if (!points.col(i).allFinite()) continue;
      for (int r = 0; r < 3; ++r) xyz.push_back(static_cast<float>(points(r, i)));
      original_index.push_back(static_cast<int>(i));
    }
    if (original_index.empty()) return;
    tree = std::make_unique<Index>(flann::Matrix<float>(xyz.data(), original_index.size(), 3),
                                   flann::KDTreeSingleIndexParams(kPointsPerLeaf));
    tree->buildIndex();
  }

  template <typename ResultSet>
  std::vector<Neighbor> search(ResultSet& result, const Eigen::Vector3d& q, std::size_t max_results) const {
    const float query[3] = {static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z())};
    tree->findNeighbors(result, query, exact);
    const std::size_t n = std::min(result.size(), max_results);
    std::vector<std::size_t> idx(n);
    std::vector<float> d2(n);
    if (n > 0) result.copy(idx.data(), d2.data(), n, exact.sorted);
    std::vector<Neighbor> out(n);
    for (std::size_t i = 0; i < n; ++i) out[i] = {original_index[idx[i]], static_cast<double>(d2[i])};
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

std::size_t NearestNeighbors::size() const { return impl_->original_index.size(); }

std::vector<Neighbor> NearestNeighbors::knn(const Eigen::Vector3d& q, int k) const {
  if (!impl_->tree || k <= 0 || !q.allFinite()) return {};
  const std::size_t kk = std::min(static_cast<std::size_t>(k), size());
  if (kk > static_cast<std::size_t>(kHeapThreshold)) {
    flann::KNNResultSet2<float> result(kk);
    return impl_->search(result, q, kk);
  }
  flann::KNNSimpleResultSet<float> result(kk);
  return impl_->search(result, q, kk);
}

Neighbor NearestNeighbors::nearest(const Eigen::Vector3d& q, double max_distance) const {
  if (!impl_->tree || !q.allFinite()) return {};
  const double gate2 = max_distance * max_distance;
  Neighbor best;
  if (gate2 < std::numeric_limits<double>::infinity()) {
    // Bounded search: FLANN keeps a neighbour when its float distance is below the bound, so the
    // bound is the next float above the largest float <= gate2. The tree then skips every branch
    // beyond the gate, and the answer is the unbounded one whenever that lies within the gate.
    float below = static_cast<float>(gate2);
    if (static_cast<double>(below) > gate2) below = std::nextafter(below, 0.0f);
    flann::KNNRadiusResultSet<float> result(std::nextafter(below, std::numeric_limits<float>::infinity()), 1);
    const std::vector<Neighbor> one = impl_->search(result, q, 1);
    if (!one.empty()) best = one[0];
  } else {
    const std::vector<Neighbor> one = knn(q, 1);
    if (!one.empty()) best = one[0];
  }
  if (best.index < 0 || best.squared_distance > gate2) return {};
  return best;
}

std::vector<Neighbor> NearestNeighbors::radius(const Eigen::Vector3d& q, double r, int max_results) const {
  if (!impl_->tree || !(r > 0.0) || !q.allFinite()) return {};
  const float r2 = static_cast<float>(r * r);
  const std::size_t cap = max_results > 0 ? static_cast<std::size_t>(max_results) : size();
  if (cap >= size()) {
    flann::RadiusResultSet<float> result(r2);
    return impl_->search(result, q, size());
  }
  flann::KNNRadiusResultSet<float> result(r2, cap);
  return impl_->search(result, q, cap);
}

}  // namespace rigcal

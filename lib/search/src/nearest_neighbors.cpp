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

// The closest point strictly below a bound, without allocating (nearest() runs in the inner loop
// of every ICP and overlap fit). It keeps what FLANN's capacity-1 result sets keep: a point
// replaces the held one only when strictly closer, and the bound then shrinks to its distance
// (KNNRadiusResultSet with a bound, KNNSimpleResultSet without: the bound is the float maximum).
class OneNearest : public flann::ResultSet<float> {
 public:
  explicit OneNearest(float bound) : worst_(bound) {}
  bool full() const override { return true; }
  void addPoint(float dist, std::size_t index) override {
    if (dist >= worst_) return;
    worst_ = dist;
    index_ = index;
    found_ = true;
  }
  float worstDist() const override { return worst_; }
  bool found() const { return found_; }
  std::size_t index() const { return index_; }

 private:
  float worst_;
  std::size_t index_ = 0;
  bool found_ = false;
};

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

  Neighbor nearest(const Eigen::Vector3d& q, float bound) const {
    const float query[3] = {static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z())};
    OneNearest result(bound);
    tree->findNeighbors(result, query, exact);
    if (!result.found()) return {};
    return {original_index[result.index()], static_cast<double>(result.worstDist())};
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
  // Bounded search: a neighbour is kept when its float distance is below the bound, so the bound
  // is the next float above the largest float <= gate2. The tree then skips every branch beyond
  // the gate, and the answer is the unbounded one whenever that lies within the gate.
  float bound = std::numeric_limits<float>::max();
  if (gate2 < std::numeric_limits<double>::infinity()) {
    float below = static_cast<float>(gate2);
    if (static_cast<double>(below) > gate2) below = std::nextafter(below, 0.0f);
    bound = std::nextafter(below, std::numeric_limits<float>::infinity());
  }
  const Neighbor best = impl_->nearest(q, bound);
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

#include "rigcal/search/nearest_neighbors.h"

// knn and radius: FLANN's single k-d tree, searched one query at a time through findNeighbors:
// the same tree (15 points per leaf), result sets and float distances as PCL's KdTreeFLANN, so
// they answer exactly as it did, without its copy of the cloud and FLANN's batch wrappers.
// nearest() (the inner loop of every ICP and overlap fit) has a tree of its own, built on its
// first query: FLANN calls a virtual result set per point it looks at, this one compares inline.
// Both are exact with float distances; a bounded search prunes every branch beyond the gate
// (tests/benchmarks/bench_nearest_neighbors.cpp).
#include <flann/algorithms/dist.h>
#include <flann/algorithms/kdtree_single_index.h>
#include <flann/util/result_set.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <numeric>
#include <vector>

namespace rigcal {
namespace {

using Index = flann::KDTreeSingleIndex<flann::L2_Simple<float>>;

constexpr int kPointsPerLeaf = 15;
// FLANN switches from its sorted-array to its heap result set above this many neighbours
// (KNN_HEAP_THRESHOLD); kept so large k answers exactly as the batch search would.
constexpr int kHeapThreshold = 250;

// A k-d tree for the one closest point strictly below a squared-distance bound: median splits on
// the widest side, at most kNearestLeaf points per leaf stored contiguously; the far side of a
// split is searched only when the split plane is closer than the bound (for the gated queries
// this cheap test beats the incremental cell distance FLANN keeps). As FLANN's capacity-1 result
// sets do, a point replaces the held one only when strictly closer, and the bound then shrinks to
// its distance.
class NearestTree {
 public:
  explicit NearestTree(const std::vector<float>& xyz) {
    const int n = static_cast<int>(xyz.size() / 3);
    std::vector<int> order(static_cast<std::size_t>(n));
    std::iota(order.begin(), order.end(), 0);
    if (n > 0) split(xyz, order, 0, n);
    points_.resize(xyz.size());
    point_.resize(order.size());
    for (std::size_t i = 0; i < order.size(); ++i) {
      std::copy_n(xyz.begin() + 3 * order[i], 3, points_.begin() + 3 * static_cast<std::ptrdiff_t>(i));
      point_[i] = order[i];
    }
  }

  /// The closest point (its row in xyz) with squared distance below `bound2`, which becomes its
  /// distance; -1 when there is none.
  int nearest(const float q[3], float& bound2) const {
    if (nodes_.empty()) return -1;
    int best = -1;
    search(0, q, bound2, best);
    return best < 0 ? -1 : point_[static_cast<std::size_t>(best)];
  }

 private:
  static constexpr int kNearestLeaf = 8;
  struct Node {
    float split = 0.0f;
    int dim = -1;     ///< -1: a leaf
    int a = 0, b = 0; ///< leaf: points [a, b); inner: the children below and above the split
  };

  int split(const std::vector<float>& xyz, std::vector<int>& order, int lo, int hi) {
    const int id = static_cast<int>(nodes_.size());
    nodes_.push_back({0.0f, -1, lo, hi});
    if (hi - lo <= kNearestLeaf) return id;
    float lo_xyz[3], hi_xyz[3];
    for (int r = 0; r < 3; ++r) lo_xyz[r] = hi_xyz[r] = xyz[3 * order[lo] + r];
    for (int i = lo + 1; i < hi; ++i)
      for (int r = 0; r < 3; ++r) {
        lo_xyz[r] = std::min(lo_xyz[r], xyz[3 * order[i] + r]);
        hi_xyz[r] = std::max(hi_xyz[r], xyz[3 * order[i] + r]);
      }
    int d = 0;
    for (int r = 1; r < 3; ++r)
      if (hi_xyz[r] - lo_xyz[r] > hi_xyz[d] - lo_xyz[d]) d = r;
    const int mid = lo + (hi - lo) / 2;
    std::nth_element(order.begin() + lo, order.begin() + mid, order.begin() + hi,
                     [&](int x, int y) { return xyz[3 * x + d] < xyz[3 * y + d]; });
    const float at = xyz[3 * order[mid] + d];
    const int below = split(xyz, order, lo, mid);
    const int above = split(xyz, order, mid, hi);
    nodes_[static_cast<std::size_t>(id)] = {at, d, below, above};
    return id;
  }

  void search(int id, const float q[3], float& bound2, int& best) const {
    const Node& node = nodes_[static_cast<std::size_t>(id)];
    if (node.dim < 0) {
      for (int i = node.a; i < node.b; ++i) {
        const float* p = &points_[3 * static_cast<std::size_t>(i)];
        const float dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
        const float d2 = dx * dx + dy * dy + dz * dz;
        if (d2 < bound2) {
          bound2 = d2;
          best = i;
        }
      }
      return;
    }
    const float diff = q[node.dim] - node.split;
    search(diff < 0.0f ? node.a : node.b, q, bound2, best);
    if (diff * diff < bound2) search(diff < 0.0f ? node.b : node.a, q, bound2, best);
  }

  std::vector<Node> nodes_;
  std::vector<float> points_;  ///< leaf order, n x 3
  std::vector<int> point_;     ///< leaf order -> row of xyz
};

}  // namespace

struct NearestNeighbors::Impl {
  std::vector<float> xyz;           ///< finite points, row-major n x 3
  std::vector<int> original_index;  ///< tree point -> column of the input
  std::unique_ptr<Index> tree;
  flann::SearchParams exact{-1, 0.0f, true};  ///< unlimited checks, no approximation, sorted
  mutable std::once_flag nearest_built;
  mutable std::unique_ptr<NearestTree> nearest_tree;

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
    std::call_once(nearest_built, [this] { nearest_tree = std::make_unique<NearestTree>(xyz); });
    const float query[3] = {static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z())};
    const int row = nearest_tree->nearest(query, bound);
    if (row < 0) return {};
    return {original_index[static_cast<std::size_t>(row)], static_cast<double>(bound)};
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

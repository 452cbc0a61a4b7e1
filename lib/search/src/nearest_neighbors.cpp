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
#include <cstdint>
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
    // Depth first, the near child first; each far child waits on the stack with its split
    // plane's squared distance, and is searched only if that is still below the bound when its
    // turn comes (after everything below the near child).
    struct Deferred {
      int id;
      float plane2;
    };
    Deferred stack[kMaxDepth];
    int top = 0, best = -1, id = 0;
    for (;;) {
      const Node& node = nodes_[static_cast<std::size_t>(id)];
      if (node.dim >= 0) {
        const float diff = q[node.dim] - node.split;
        stack[top++] = {diff < 0.0f ? node.b : node.a, diff * diff};
        id = diff < 0.0f ? node.a : node.b;
        continue;
      }
      for (int i = node.a; i < node.b; ++i) {
        const float* p = &points_[3 * static_cast<std::size_t>(i)];
        const float dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
        const float d2 = dx * dx + dy * dy + dz * dz;
        if (d2 < bound2) {
          bound2 = d2;
          best = i;
        }
      }
      do {
        if (top == 0) return best < 0 ? -1 : point_[static_cast<std::size_t>(best)];
        --top;
      } while (!(stack[top].plane2 < bound2));
      id = stack[top].id;
    }
  }

 private:
  static constexpr int kNearestLeaf = 8;
  /// Median splits halve the points, so a tree of int-indexed points is at most 31 levels deep.
  static constexpr int kMaxDepth = 32;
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

  std::vector<Node> nodes_;
  std::vector<float> points_;  ///< leaf order, n x 3
  std::vector<int> point_;     ///< leaf order -> row of xyz
};

// The Chebyshev distance, in cells, from every cell of a regular grid over the points' box to the
// nearest cell that holds a point (capped at 255). When the query's cell is D from every point's,
// each point lies D or more cells away along some axis, so more than (D - 1) cell edges from the
// query: a gated nearest() whose gate is shorter has no answer and needs no tree search. Most gated
// queries of the overlap fits and ICPs land far from the map (the parts of a scan the map does not
// see), and each would walk the tree down to its leaves first. The grid has at most
// kCellsPerPoint cells per point, so its build and memory are linear in the points.
class EmptySpace {
 public:
  explicit EmptySpace(const std::vector<float>& xyz) {
    const std::size_t n = xyz.size() / 3;
    if (n == 0) return;
    for (int r = 0; r < 3; ++r) lo_[r] = hi_[r] = xyz[static_cast<std::size_t>(r)];
    for (std::size_t i = 0; i < n; ++i)
      for (int r = 0; r < 3; ++r) {
        lo_[r] = std::min(lo_[r], static_cast<double>(xyz[3 * i + r]));
        hi_[r] = std::max(hi_[r], static_cast<double>(xyz[3 * i + r]));
      }
    // The cell: the cube of the box's volume per kCellsPerPoint points, grown until the cells fit.
    const double max_cells = kCellsPerPoint * static_cast<double>(n);
    double volume = 1.0, longest = 0.0;
    for (int r = 0; r < 3; ++r) longest = std::max(longest, hi_[r] - lo_[r]);
    if (!(longest > 0.0)) return;
    for (int r = 0; r < 3; ++r) volume *= std::max(hi_[r] - lo_[r], longest * 1e-6);
    cell_ = std::cbrt(volume / max_cells);
    const auto cells = [&] {
      double c = 1.0;
      for (int r = 0; r < 3; ++r) c *= std::floor((hi_[r] - lo_[r]) / cell_) + 3.0;  // one pad cell per side
      return c;
    };
    while (cells() > max_cells) cell_ *= 1.25;
    for (int r = 0; r < 3; ++r) dims_[r] = static_cast<int>(std::floor((hi_[r] - lo_[r]) / cell_)) + 3;
    stride_[0] = 1;
    stride_[1] = dims_[0];
    stride_[2] = static_cast<std::ptrdiff_t>(dims_[0]) * dims_[1];
    steps_ = std::vector<std::uint8_t>(static_cast<std::size_t>(stride_[2] * dims_[2]), kFar);
    for (std::size_t i = 0; i < n; ++i) {
      const double p[3] = {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]};
      steps_[static_cast<std::size_t>(index(p))] = 0;
    }
    // Two raster passes, each taking one more than the least of the 13 neighbours already passed:
    // with unit steps to all 26 neighbours this is the Chebyshev distance (in cells, capped). The
    // pad cells are never updated, so no neighbour lies outside the grid.
    std::vector<std::ptrdiff_t> before;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const std::ptrdiff_t d = dx * stride_[0] + dy * stride_[1] + dz * stride_[2];
          if (d < 0) before.push_back(d);
        }
    const auto relax = [&](std::ptrdiff_t c, int sign) {
      int least = steps_[static_cast<std::size_t>(c)];
      for (const std::ptrdiff_t d : before) least = std::min(least, steps_[static_cast<std::size_t>(c + sign * d)] + 1);
      steps_[static_cast<std::size_t>(c)] = static_cast<std::uint8_t>(std::min<int>(least, kFar));
    };
    for (int z = 1; z + 1 < dims_[2]; ++z)
      for (int y = 1; y + 1 < dims_[1]; ++y)
        for (int x = 1; x + 1 < dims_[0]; ++x) relax(x + y * stride_[1] + z * stride_[2], 1);
    for (int z = dims_[2] - 2; z >= 1; --z)
      for (int y = dims_[1] - 2; y >= 1; --y)
        for (int x = dims_[0] - 2; x >= 1; --x) relax(x + y * stride_[1] + z * stride_[2], -1);
  }

  /// True when no point lies within `gate` [m] of q; false when one may.
  bool beyond(const float q[3], double gate) const {
    if (steps_.empty()) return false;
    // Clamping q to the box moves it no farther from any point (the box is convex), so the
    // clamped query's cell bounds q's distance too, as does the distance to the box itself.
    double c[3], outside2 = 0.0;
    for (int r = 0; r < 3; ++r) {
      c[r] = std::clamp(static_cast<double>(q[r]), lo_[r], hi_[r]);
      outside2 += (q[r] - c[r]) * (q[r] - c[r]);
    }
    const int steps = steps_[static_cast<std::size_t>(index(c))];
    const double apart = std::max(std::sqrt(outside2), (steps - 1) * cell_);
    // The margin covers the rounding of cell indices and of the tree's float distances.
    return apart > gate * (1.0 + kMargin) + kMargin;
  }

 private:
  static constexpr double kCellsPerPoint = 4.0;
  static constexpr std::uint8_t kFar = 255;
  static constexpr double kMargin = 1e-6;

  std::ptrdiff_t index(const double p[3]) const {
    std::ptrdiff_t at = 0;
    for (int r = 0; r < 3; ++r) {
      const int i = std::clamp(static_cast<int>(std::floor((p[r] - lo_[r]) / cell_)), 0, dims_[r] - 3) + 1;
      at += i * stride_[r];
    }
    return at;
  }

  double lo_[3] = {0.0, 0.0, 0.0}, hi_[3] = {0.0, 0.0, 0.0};
  double cell_ = 0.0;
  int dims_[3] = {0, 0, 0};
  std::ptrdiff_t stride_[3] = {0, 0, 0};
  std::vector<std::uint8_t> steps_;  ///< Chebyshev cells to the nearest point's cell, per cell
};

}  // namespace

struct NearestNeighbors::Impl {
  std::vector<float> xyz;           ///< finite points, row-major n x 3
  std::vector<int> original_index;  ///< tree point -> column of the input
  std::unique_ptr<Index> tree;
  flann::SearchParams exact{-1, 0.0f, true};  ///< unlimited checks, no approximation, sorted
  mutable std::once_flag nearest_built;
  mutable std::unique_ptr<NearestTree> nearest_tree;
  mutable std::unique_ptr<EmptySpace> empty_space;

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
    std::call_once(nearest_built, [this] {
      nearest_tree = std::make_unique<NearestTree>(xyz);
      empty_space = std::make_unique<EmptySpace>(xyz);
    });
    const float query[3] = {static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z())};
    if (bound < std::numeric_limits<float>::max() && empty_space->beyond(query, std::sqrt(static_cast<double>(bound))))
      return {};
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

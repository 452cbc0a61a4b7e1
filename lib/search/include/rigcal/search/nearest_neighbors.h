// Nearest-neighbour queries over a fixed 3-D point set: a k-d tree (FLANN's, which PCL ships,
// behind a pimpl, so no FLANN or PCL type reaches this header). Build once, query many times;
// queries are const and may run concurrently from several threads.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <limits>
#include <memory>
#include <vector>

namespace rigcal {

struct Neighbor {
  int index = -1;                  ///< column of the point set the tree was built from
  double squared_distance = 0.0;   ///< [m^2]
};

class NearestNeighbors {
 public:
  /// Builds the tree over the columns of `points` [m] (non-finite columns are skipped but keep
  /// their indices out of every answer). An empty set gives empty answers.
  explicit NearestNeighbors(const Eigen::Matrix3Xf& points);
  explicit NearestNeighbors(const Eigen::Matrix3Xd& points);
  ~NearestNeighbors();
  NearestNeighbors(NearestNeighbors&&) noexcept;
  NearestNeighbors& operator=(NearestNeighbors&&) noexcept;
  NearestNeighbors(const NearestNeighbors&) = delete;
  NearestNeighbors& operator=(const NearestNeighbors&) = delete;

  std::size_t size() const;  ///< points in the tree
  /// The k nearest points, closest first (fewer when the set is smaller).
  std::vector<Neighbor> knn(const Eigen::Vector3d& query, int k) const;
  /// The closest point, or index -1 when the set is empty or nothing lies within max_distance [m].
  /// A finite max_distance bounds the search (branches beyond it are never visited), so a gated
  /// query costs far less than an unbounded one when the query is far from the set.
  Neighbor nearest(const Eigen::Vector3d& query,
                   double max_distance = std::numeric_limits<double>::infinity()) const;
  /// All points within `radius` [m], closest first; at most max_results when > 0.
  std::vector<Neighbor> radius(const Eigen::Vector3d& query, double radius, int max_results = 0) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rigcal

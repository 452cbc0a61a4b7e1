// Hash grid of root voxels (DESIGN.md "Voxel association", step 1): every point of every scan,
// mapped to W with its scan's virtual pose G = T_W_B(j) T_B_L(k), lands in the root voxel
// floor(p_W / L). The grid stores references (scan, point), never the points.
#pragma once

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "rigcal/core/scan.h"
#include "rigcal/core/se3.h"

namespace rigcal {

/// A point of the input, by scan index (into the associator's sorted scan list) and column.
struct PointRef {
  std::uint32_t scan;
  std::uint32_t point;
  bool operator<(const PointRef& o) const { return scan != o.scan ? scan < o.scan : point < o.point; }
};

/// Integer coordinates of a root voxel: floor(p_W / L) per axis.
struct VoxelKey {
  std::int32_t x = 0, y = 0, z = 0;
  bool operator==(const VoxelKey& o) const { return x == o.x && y == o.y && z == o.z; }
  bool operator<(const VoxelKey& o) const {
    return x != o.x ? x < o.x : (y != o.y ? y < o.y : z < o.z);
  }
};

struct VoxelKeyHash {
  std::size_t operator()(const VoxelKey& k) const {
    return (static_cast<std::size_t>(static_cast<std::uint32_t>(k.x)) * 73856093u) ^
           (static_cast<std::size_t>(static_cast<std::uint32_t>(k.y)) * 19349663u) ^
           (static_cast<std::size_t>(static_cast<std::uint32_t>(k.z)) * 83492791u);
  }
};

class VoxelGrid {
 public:
  struct Root {
    VoxelKey key;
    std::vector<PointRef> refs;  ///< sorted by (scan, point)
  };

  /// Drops everything and inserts all points of scans[s] with virtual pose G_W_L[s].
  void build(const std::vector<const Scan*>& scans, const std::vector<SE3>& G_W_L, double root_size_m);

  /// True if the grid was built from these scans (same objects and sizes) with this root size.
  bool compatible(const std::vector<const Scan*>& scans, double root_size_m) const;

  /// Re-inserts only the scans whose points may have moved more than tolerance_m since they were
  /// inserted (bound: |R_new - R_old|_2 r_max + |t_new - t_old|); the others keep their voxels.
  /// Requires compatible(). Returns the number of scans re-inserted.
  int update(const std::vector<SE3>& G_W_L, double tolerance_m);

  const std::vector<Root>& roots() const { return roots_; }
  /// Root indices in increasing key order: the deterministic output order.
  std::vector<std::uint32_t> sortedOrder() const;
  double rootSize() const { return root_size_m_; }

 private:
  void insertScan(std::uint32_t s, std::vector<char>* touched);
  void compact();

  double root_size_m_ = 0.0;
  std::vector<const Scan*> scans_;
  std::vector<std::size_t> scan_sizes_;
  std::vector<SE3> G_inserted_;  ///< per scan, the virtual pose its points were inserted with
  std::vector<double> r_max_;    ///< per scan, max |p_L| [m]
  std::unordered_map<VoxelKey, std::uint32_t, VoxelKeyHash> index_;
  std::vector<Root> roots_;
};

}  // namespace rigcal

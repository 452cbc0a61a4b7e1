// What the association did, for the report, and the label bookkeeping that scores it against the
// simulator's plane_id.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <vector>

namespace rigcal {

/// Why a leaf voxel produced no feature.
enum class VoxelRejection : int {
  kTooFewPoints = 0,  ///< fewer than min_points
  kTooFewScans = 1,   ///< observed by fewer than min_scans (keyframe, lidar) scans
  kNotPlanar = 2,     ///< lambda_3 / lambda_2 above the plane threshold at max_depth
  kLineLike = 3,      ///< lambda_2 / lambda_1 below the line floor at max_depth (edges off)
  kOutliers = 4,      ///< points trimmed off an accepted plane (voxels: planes that lost points)
};
inline constexpr int kNumVoxelRejections = 5;
const char* toString(VoxelRejection r);

struct AssociationStats {
  std::size_t num_points = 0;         ///< points in the input
  std::size_t points_used = 0;        ///< points in some feature's clusters
  std::size_t num_root_voxels = 0;    ///< occupied root voxels
  int num_plane_features = 0;
  int num_edge_features = 0;
  std::vector<int> features_per_lidar;           ///< [k]: features with an observation of lidar k
  std::vector<std::size_t> points_used_per_lidar;  ///< [k]
  /// [k][l]: features observed by both lidar k and lidar l (co-visibility); diagonal = per lidar.
  std::vector<std::vector<int>> features_per_lidar_pair;
  std::array<std::size_t, kNumVoxelRejections> rejected_voxels{};  ///< by VoxelRejection
  std::array<std::size_t, kNumVoxelRejections> rejected_points{};  ///< their points
  bool grid_rebuilt = false;    ///< the grid was built afresh this call
  int scans_reinserted = 0;     ///< scans (re-)inserted into the grid this call
  double grid_time_s = 0.0;     ///< wall time of grid build / update [s]
  double cut_time_s = 0.0;      ///< wall time of the cut and cluster building [s]
};

/// Points of one label in one feature.
struct LabelCount {
  std::int32_t label = -1;
  std::uint32_t count = 0;
};
/// Per feature, its points counted by label, sorted by label (empty when the scans carry none).
using FeatureLabels = std::vector<LabelCount>;

/// Fraction of clustered points whose label is their feature's majority plane label; points of a
/// feature whose best label is -1 (no plane) all count as impure. 1 when nothing is clustered.
double associationPurity(const std::vector<FeatureLabels>& labels);

/// Clustered points per label over all features.
std::map<std::int32_t, std::size_t> clusteredPointsPerLabel(const std::vector<FeatureLabels>& labels);

}  // namespace rigcal

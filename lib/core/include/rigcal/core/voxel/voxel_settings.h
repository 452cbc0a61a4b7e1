// Settings of the adaptive voxel association (DESIGN.md "Voxel association"; BALM2 Sec. VII-A,
// parameters L, l_max, n_min, gamma) and its coarse-to-fine schedule.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "rigcal/core/cluster.h"

namespace rigcal {

/// What one round of the coarse-to-fine schedule overrides. Eigenvalues of a voxel's scatter are
/// lambda_1 >= lambda_2 >= lambda_3 (variances, m^2); thresholds are ratios of them.
struct AssociationRound {
  double root_voxel_size_m = 1.0;  ///< L [m]
  double plane_threshold = 0.04;   ///< accept a plane when lambda_3 / lambda_2 < this [-] (gamma)
};

/// The default schedule: a coarse round that tolerates the blur of a state a few degrees off
/// (2 m roots, gamma = 1/16), then 1 m roots at BALM2's gamma = 1/25 for the remaining rounds.
std::vector<AssociationRound> defaultAssociationSchedule();

struct VoxelSettings {
  double root_voxel_size_m = 1.0;  ///< L: edge of a root voxel [m] (BALM2: 1 m indoor, 2 m urban)
  int max_depth = 3;               ///< l_max: a root voxel is split at most this many times [-]
  double plane_threshold = 0.04;   ///< plane when lambda_3 / lambda_2 < this [-] (BALM2 gamma = 1/25)
  double line_floor = 0.01;        ///< not a plane but a line when lambda_2 / lambda_1 < this [-]
  /// After a voxel passes the plane test, points farther from its plane than this many RMS
  /// thicknesses sqrt(lambda_3) are dropped and the plane refitted until nothing changes, which
  /// keeps the sliver of a neighbouring face out of a corner voxel [-]; 0 disables.
  double outlier_sigma = 3.0;
  int outlier_iterations = 8;  ///< most refits of the trimming [-]
  int min_points = 20;             ///< n_min: fewest points for a feature test [-]
  int min_scans = 2;               ///< fewest distinct (keyframe, lidar) scans observing a feature [-]
  bool edge_features = false;      ///< also emit line-like voxels as edge features (off: BALM2 VII-A)
  /// Also return, per feature and observation, the indices of its points in the scan
  /// (AssociationResult::point_indices), for baselines that need the raw points (rigcal bench).
  bool keep_point_indices = false;
  int num_threads = 1;             ///< worker threads over root voxels [-] (>= 1)
  /// Per lidar (index = ScanRef::lidar) point noise for the clusters' noise moments; a lidar
  /// without an entry uses PointNoiseModel's defaults.
  std::vector<PointNoiseModel> noise_models;
  /// Also accumulate each cluster's noise moments (ClusterObservation::noise, the input of the
  /// sandwich covariance, covariance.h). Off, they stay zero (a covariance formed from them falls
  /// back to isotropic noise) and the cut saves a 9 x 9 update per clustered point: for
  /// associations whose features only enter a solve.
  bool noise_moments = true;
  /// A scan keeps its place in the grid between rounds while none of its points moved more than
  /// this since it was inserted [m]; otherwise it is re-inserted (VoxelAssociator only).
  double grid_reuse_tolerance_m = 0.01;
  /// Coarse-to-fine rounds; forRound(r) applies round min(r, size-1). Empty: no overrides.
  std::vector<AssociationRound> schedule = defaultAssociationSchedule();

  /// These settings with round r of the schedule applied.
  VoxelSettings forRound(std::size_t r) const;

  /// False (with the reason in *why when given) if a field is out of range.
  bool isValid(std::string* why = nullptr) const;
};

}  // namespace rigcal

// Adaptive voxel association (DESIGN.md "Voxel association"): from raw scans and the current state
// to point clusters per (feature, keyframe, lidar), re-run between optimisation rounds.
//
//   AssociationInput in{scans, T_W_B, T_B_L};
//   VoxelAssociator assoc(settings);
//   for (round r) { AssociationResult a = assoc.associate(in, r); ... optimise, update in.T_* ... }
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rigcal/core/observations.h"
#include "rigcal/core/scan.h"
#include "rigcal/core/se3.h"
#include "rigcal/core/voxel/association_stats.h"
#include "rigcal/core/voxel/voxel_grid.h"
#include "rigcal/core/voxel/voxel_settings.h"

namespace rigcal {

/// One scan of lidar k at keyframe j; the scan is not copied and must outlive the associator.
struct ScanRef {
  int keyframe = 0;
  int lidar = 0;
  const Scan* scan = nullptr;
};

/// The scans and the current state. A point p_L of scan (j, k) is at T_W_B[j] * T_B_L[k] * p_L.
struct AssociationInput {
  std::vector<ScanRef> scans;  ///< any order; at most one per (keyframe, lidar)
  std::vector<SE3> T_W_B;      ///< base poses, by keyframe
  std::vector<SE3> T_B_L;      ///< extrinsics, by lidar (identity for the base lidar)
};

enum class AssociationStatus { kOk, kInvalidInput };

struct AssociationResult {
  AssociationStatus status = AssociationStatus::kOk;
  std::string message;                ///< why, when not ok
  Features features;                  ///< sorted by root voxel key, then depth-first child order
  std::vector<FeatureLabels> labels;  ///< per feature; empty vectors when the scans have no labels
  /// Per feature, per observation: indices of its points in that scan's points (only with
  /// VoxelSettings::keep_point_indices; empty otherwise).
  std::vector<std::vector<std::vector<std::uint32_t>>> point_indices;
  AssociationStats stats;
  bool ok() const { return status == AssociationStatus::kOk; }
};

/// Keeps the root-voxel grid between calls so that re-association after a small state update
/// re-inserts only the scans that moved more than settings.grid_reuse_tolerance_m.
class VoxelAssociator {
 public:
  explicit VoxelAssociator(VoxelSettings settings = {}) : settings_(std::move(settings)) {}

  /// Associates with the settings as given (schedule not applied).
  AssociationResult associate(const AssociationInput& input) { return run(input, settings_); }
  /// Associates with round r of the schedule applied (VoxelSettings::forRound).
  AssociationResult associate(const AssociationInput& input, std::size_t round) {
    return run(input, settings_.forRound(round));
  }

  const VoxelSettings& settings() const { return settings_; }
  /// VoxelSettings::noise_moments for the next calls (the grid is kept).
  void setNoiseMoments(bool on) { settings_.noise_moments = on; }
  /// Forgets the grid; the next call builds it afresh.
  void reset() { grid_ = VoxelGrid(); }

 private:
  AssociationResult run(const AssociationInput& input, const VoxelSettings& settings);

  VoxelSettings settings_;
  VoxelGrid grid_;
};

/// One-shot association with exactly these settings (no grid reuse, schedule not applied).
AssociationResult associateVoxels(const AssociationInput& input, const VoxelSettings& settings);

}  // namespace rigcal

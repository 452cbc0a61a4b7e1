// The adaptive cut of one root voxel (DESIGN.md "Voxel association", step 2; BALM2 Sec. VII-A,
// after BALM's adaptive voxelization): test the voxel's points for a plane (or an edge); if the
// test fails, split into 8 children, down to max_depth; emit one Feature per accepted voxel with
// one cluster per observing (keyframe, lidar) scan in that lidar's frame (step 3).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "rigcal/core/observations.h"
#include "rigcal/core/voxel/association_stats.h"
#include "rigcal/core/voxel/voxel_grid.h"
#include "rigcal/core/voxel/voxel_settings.h"

namespace rigcal {

enum class VoxelShape { kPlane, kLine, kNeither };

/// Shape of a point scatter A (eq. 16) from its eigenvalues lambda_1 >= lambda_2 >= lambda_3:
/// a line when lambda_2 / lambda_1 < line_floor; else a plane when lambda_3 / lambda_2 <
/// plane_threshold. eigenvalues (optional) receives (lambda_3, lambda_2, lambda_1).
VoxelShape classifyScatter(const Mat3& A, double plane_threshold, double line_floor,
                           Vec3* eigenvalues = nullptr);

/// Everything the cut reads, shared read-only by the worker threads.
struct VoxelCutContext {
  const VoxelSettings* settings = nullptr;
  std::vector<const Scan*> scans;     ///< by scan index, sorted by (keyframe, lidar)
  std::vector<int> keyframe, lidar;   ///< by scan index
  std::vector<Mat3> R_W_L;            ///< by scan index: rotation of G = T_W_B(j) T_B_L(k)
  std::vector<Vec3> t_W_L;            ///< by scan index: translation of G [m]
  std::vector<PointNoiseModel> noise;  ///< by lidar
  bool has_labels = false;            ///< every scan carries per-point labels
};

/// What one root voxel produced.
struct VoxelCutOutput {
  Features features;
  std::vector<FeatureLabels> labels;  ///< per feature (empty vectors when unlabelled)
  /// Per feature, per observation: point indices into its scan (VoxelSettings::keep_point_indices).
  std::vector<std::vector<std::vector<std::uint32_t>>> point_indices;
  std::array<std::size_t, kNumVoxelRejections> rejected_voxels{};
  std::array<std::size_t, kNumVoxelRejections> rejected_points{};
};

/// Per-thread scratch, reused across root voxels so the cut allocates once per thread.
struct VoxelCutScratch {
  std::vector<PointRef> refs, tmp;
  std::vector<unsigned char> octant;
  std::vector<unsigned char> keep;
  std::vector<Vec3> world, tmp_world;  ///< transient p_W - root centre per ref [m]
};

/// Cuts one root voxel and appends its features (in depth-first child order) to *out.
void cutRootVoxel(const VoxelCutContext& ctx, const VoxelGrid::Root& root, double root_size_m,
                  VoxelCutScratch* scratch, VoxelCutOutput* out);

}  // namespace rigcal

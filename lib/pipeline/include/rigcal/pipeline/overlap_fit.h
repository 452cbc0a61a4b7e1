// Overlap fit of the automatic initial guess (docs/initial-guess.md): the base map (the base
// lidar's keyframe scans placed by T_W_B, voxelised, with planar normals) and the joint
// point-to-plane Gauss-Newton fit of one X = T_B_L to a lidar's keyframe scans placed through
// T_W_B(j) X. Used by the candidate searches (candidate_search.h) and the orchestration
// (initial_guess.h). Frames: W = first keyframe, X = T_B_L. Units: metres, radians.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "rigcal/core/se3.h"
#include "rigcal/pipeline/capture.h"
#include "rigcal/search/nearest_neighbors.h"

namespace rigcal {

/// A normal column whose squared norm is below this is "no valid normal" (the zero column) [-].
inline constexpr double kMinNormalSquaredNorm = 0.5;

struct BaseMap {
  Eigen::Matrix3Xf points;
  Eigen::Matrix3Xd normals;  ///< zero column: no valid normal
  std::unique_ptr<NearestNeighbors> tree;
  /// The same map voxelised again at kCoarseScanVoxelM (normals of the same k), for the first,
  /// wide-gated fits of the candidate scoring: a query whose nearest point is far visits every
  /// cell within that distance, up to 9x fewer on a densely sampled surface at 3x the voxel.
  /// Null inside a coarse map.
  std::unique_ptr<BaseMap> coarse;
};

/// PCA normal of each point's k-neighbourhood where it is planar (the smallest spread below
/// kPlanarSpreadRatio of the middle one, at least kMinNormalNeighbors neighbours); a zero column
/// elsewhere.
inline constexpr int kMinNormalNeighbors = 5;
inline constexpr double kPlanarSpreadRatio = 0.1;
Eigen::Matrix3Xd planarNormals(const Eigen::Matrix3Xf& points, const NearestNeighbors& tree, int k);
/// Column i of planarNormals (zero where not planar), for callers that need a few of them.
Vec3 planarNormal(const Eigen::Matrix3Xf& points, const NearestNeighbors& tree, int k, Eigen::Index i);

/// The base lidar's keyframe scans in W, voxelised at voxel_m, with a k-d tree and the planar
/// normals of normal_neighbors neighbours, and its coarse copy.
BaseMap buildBaseMap(const KeyframedCapture& capture, double voxel_m, int normal_neighbors);

struct OverlapResult {
  SE3 X = SE3::Identity();
  double share = 0.0;  ///< source points within score_distance of the map after the fit [-]
  double rmse_m = 0.0; ///< point-to-plane rmse of the gated inliers [m]
  int inliers = 0;
  bool ok = false;
};

/// Joint point-to-plane Gauss-Newton over X with every scan j at T_W_B(j) X: residual
/// n^T (T_W_B(j) X p - q), X perturbed by the left [+] in B, so d(T_W_B X p) = R_j (-[X p]x d_r + d_t).
/// Huber weights (huber_m), a gate starting at gate_m that shrinks to kOverlapGateRmseFactor x
/// rmse + min_gate_m (never below min_gate_m); stops after `iterations` or a step below
/// kOverlapMinStep; ok needs kOverlapMinInliers inliers.
inline constexpr double kOverlapGateRmseFactor = 3.0;
inline constexpr int kOverlapMinInliers = 12;
inline constexpr double kOverlapMinStep = 1e-7;      ///< [rad], [m]
inline constexpr double kOverlapDamping = 1e-9;      ///< LDLT damping relative to max(1, tr H) [-]
OverlapResult overlapFit(const std::vector<Eigen::Matrix3Xd>& sources, const std::vector<SE3>& poses,
                         const BaseMap& map, const SE3& X0, int iterations, double gate_m, double min_gate_m,
                         double huber_m, double score_distance_m);

/// overlapFit in instalments, for a search that drops candidates between them: the constructor
/// scores X0, run(n) takes up to n more Gauss-Newton steps, and run(a) then run(b) ends exactly
/// where overlapFit with a + b iterations does. The sources, poses and map must outlive it.
class OverlapFit {
 public:
  OverlapFit(const std::vector<Eigen::Matrix3Xd>& sources, const std::vector<SE3>& poses, const BaseMap& map,
             const SE3& X0, double gate_m, double min_gate_m, double huber_m, double score_distance_m);
  void run(int steps);
  OverlapResult result() const;

 private:
  void evaluate();

  const std::vector<Eigen::Matrix3Xd>* sources_;
  const std::vector<SE3>* poses_;
  const BaseMap* map_;
  double gate_, min_gate_, huber_, score_distance_;
  OverlapResult out_;
  Mat6 H_ = Mat6::Zero();  ///< normal equations at out_.X
  Vec6 g_ = Vec6::Zero();
  bool done_ = false;      ///< too few inliers, a non-finite step or a step below kOverlapMinStep
};

/// Scans `which` of lidar l voxelised at voxel_m and thinned by a stride to at most max_points.
std::vector<Eigen::Matrix3Xd> downsampledScans(const KeyframedLidar& l, const std::vector<std::size_t>& which,
                                               double voxel_m, Eigen::Index max_points);

/// Up to `count` indices spread evenly over 0 .. n-1 (first and last included).
std::vector<std::size_t> spreadIndices(std::size_t n, int count);

/// Keyframe scans of lidar k with their base poses T_W_B(j): `coarse` at kCoarseScanVoxelM voxels
/// and at most kCoarseScanPoints points, `fine` at the caller's voxel and point count.
inline constexpr double kCoarseScanVoxelM = 0.3;
inline constexpr Eigen::Index kCoarseScanPoints = 1500;
struct PlacedScans {
  std::vector<Eigen::Matrix3Xd> coarse, fine;
  std::vector<SE3> poses;
};
PlacedScans placedScans(const KeyframedCapture& capture, int k, int keyframes, double fine_voxel_m,
                        Eigen::Index fine_points);

}  // namespace rigcal

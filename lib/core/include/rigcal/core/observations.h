// What the bundle adjustment sees of the data: features, each observed by clusters of points of
// (keyframe j, lidar k) scans, the clusters given in the lidar's own frame (BALM2 eq. 23, 54).
#pragma once

#include <vector>

#include "rigcal/core/cluster.h"

namespace rigcal {

enum class FeatureKind { kPlane, kEdge };

/// The points of one feature seen in one (keyframe, lidar) scan, in that lidar's frame.
struct ClusterObservation {
  int keyframe = 0;       ///< j
  int lidar = 0;          ///< k (index into the rig's lidar list; the base lidar is index 0)
  PointCluster cluster;   ///< C_ijk in frame L_k
  ClusterNoise noise;     ///< noise moments of C_ijk (lidar frame), for the sandwich covariance
};

/// One plane or edge feature. Observations are sorted by (keyframe, lidar) and non-empty.
struct Feature {
  FeatureKind kind = FeatureKind::kPlane;
  std::vector<ClusterObservation> observations;
  int label = -1;         ///< ground-truth plane id where known (simulator), else -1
};

using Features = std::vector<Feature>;

}  // namespace rigcal

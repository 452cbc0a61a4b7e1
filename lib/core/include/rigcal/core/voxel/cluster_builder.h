// Builds one ClusterObservation (cluster coordinate and noise moments, lidar frame) point by point,
// without storing the points.
#pragma once

#include "rigcal/core/cluster.h"

namespace rigcal {

/// Noise moments of a cluster (BALM2 eq. 45-46, Supplementary II-F) accumulated in O(45) per point
/// instead of the generic B Sigma B^T (about 320 multiplications): with the range/angle model
///   Sigma_p = s_r^2 u u^T + (r s_a)^2 (I - u u^T) = a p p^T + b I,
///   a = s_r^2 / r^2 - s_a^2,  b = s_a^2 r^2,
/// B Sigma_p B^T = a (B p)(B p)^T + b B B^T, where B p = [vech(2 p p^T); p] and B B^T is linear in
/// p p^T, p and 1, so only sum a w w^T (9x9), sum b p p^T, sum b p and sum b are kept.
/// The result equals ClusterNoise::add over the same points (tested).
class NoiseAccumulator {
 public:
  explicit NoiseAccumulator(const PointNoiseModel& model)
      : sr2_(model.range_sigma_m * model.range_sigma_m),
        sa2_(model.angle_sigma_rad * model.angle_sigma_rad) {}

  /// Adds the point p_L (lidar frame, metres).
  void add(const Vec3& p_L);

  /// The accumulated moments.
  ClusterNoise finish() const;

 private:
  double sr2_, sa2_;
  ClusterNoise::Mat9 Sa_ = ClusterNoise::Mat9::Zero();  // sum a w w^T (upper triangle)
  Mat3 Sb2_ = Mat3::Zero();                            // sum b p p^T
  Vec3 Sb1_ = Vec3::Zero();                            // sum b p
  double Sb0_ = 0.0;                                   // sum b
};

/// Cluster coordinate of the points of one scan in one feature, accumulated about the first point
/// (so that points 100 m from the lidar keep the digits of their few-centimetre scatter) and
/// shifted back once at the end with Theorem 1.
class ClusterBuilder {
 public:
  void add(const Vec3& p_L) {
    if (cluster_.N == 0.0) ref_ = p_L;
    cluster_.add(p_L - ref_);
  }
  PointCluster finish() const;
  double size() const { return cluster_.N; }

 private:
  Vec3 ref_ = Vec3::Zero();
  PointCluster cluster_;  // about ref_
};

}  // namespace rigcal

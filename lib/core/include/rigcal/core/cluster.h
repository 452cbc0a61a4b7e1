// Point clusters (BALM2 eq. 10-23): the 4x4 coordinate C = sum_p [p;1][p;1]^T = [[P, v], [v^T, N]]
// of a set of points, which is all the bundle adjustment needs of them (Theorems 1-2).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "rigcal/core/noise_defaults.h"
#include "rigcal/core/se3.h"

namespace rigcal {

/// Cluster coordinate (P, v, N) of eq. 10 / 23. Frame: whatever frame the points were in.
struct PointCluster {
  Mat3 P = Mat3::Zero();  ///< sum p p^T  [m^2]
  Vec3 v = Vec3::Zero();  ///< sum p      [m]
  double N = 0.0;         ///< number of points

  /// Builds the cluster of n points given as a 3 x n column array, in double.
  /// Sums are formed about a reference point (the first point) and shifted back once at the end:
  /// summing p p^T directly loses about log10(|p|^2 / s^2) digits of the scatter s before it is
  /// ever used, which is what makes float accumulation of lidar points at 100 m unusable.
  static PointCluster fromPoints(const Eigen::Ref<const Eigen::Matrix3Xd>& points);

  /// Adds one point (Theorem 2 with a one-point cluster).
  void add(const Vec3& p);

  /// Theorem 2: coordinate of the merged cluster is the sum.
  PointCluster& operator+=(const PointCluster& other);

  /// Theorem 1: coordinate of T o C is T C T^T.
  PointCluster transformed(const SE3& T) const;

  /// The 4x4 coordinate C.
  Mat4 matrix() const;

  /// A(C) = P/N - v v^T / N^2 (eq. 16): the scatter covariance of the points. Requires N > 0.
  Mat3 scatter() const;

  /// Mean point v / N. Requires N > 0.
  Vec3 mean() const { return v / N; }

  bool empty() const { return N <= 0.0; }
};

/// Theorem 2 over a feature's clusters: the coordinate of their union (summed in order).
inline PointCluster mergedCluster(const std::vector<PointCluster>& clusters) {
  PointCluster merged;
  for (const auto& c : clusters) merged += c;
  return merged;
}

/// Per-point noise model of a lidar (Supplementary II-F): range noise along the ray and angular
/// noise across it, Sigma_p = s_r^2 u u^T + (r s_a)^2 (I - u u^T), u = p / |p|, r = |p|.
struct PointNoiseModel {
  double range_sigma_m = kDefaultRangeSigmaM;  ///< s_r [m]
  double angle_sigma_rad = 0.0;   ///< s_a [rad]

  /// Covariance of a point p given in the lidar frame [m^2].
  Mat3 covariance(const Vec3& p_L) const;
};

/// Noise moments of one cluster for the sandwich covariance (BALM2 eq. 45-46, 132-150):
/// the 9x9 covariance of the cluster-coordinate error [vech(dP); dv], with
/// vech(dP) = [dP_xx, dP_xy, dP_xz, dP_yy, dP_yz, dP_zz], accumulated from the per-point
/// covariances in the lidar frame. dC = sum_k B_k dp_k (eq. 46) so Sigma_dC = sum_k B_k Sigma_k B_k^T.
struct ClusterNoise {
  using Mat9 = Eigen::Matrix<double, 9, 9>;
  Mat9 covariance = Mat9::Zero();

  /// Adds the point p (lidar frame) with covariance Sigma_p.
  void add(const Vec3& p, const Mat3& Sigma_p);
  ClusterNoise& operator+=(const ClusterNoise& other) {
    covariance += other.covariance;
    return *this;
  }
};

/// Index pairs (a, b), a <= b, of the six vech entries in the order of ClusterNoise.
inline constexpr int kVechRow[6] = {0, 0, 0, 1, 1, 2};
inline constexpr int kVechCol[6] = {0, 1, 2, 1, 2, 2};

}  // namespace rigcal

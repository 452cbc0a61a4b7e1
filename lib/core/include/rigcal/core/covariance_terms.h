// Covariance terms measured on the capture itself (docs/algorithms.md "Reported covariance"):
// what point noise does not explain. Each term is a covariance of the free extrinsics (the layout
// of ExtrinsicCovariance: left [+] tangent [rx ry rz tx ty tz] per free lidar, lidar order), built
// from re-solutions of the rig that start at the solution:
// - the keyframe-block jackknife: the spread of the solutions with one block of keyframes left out
//   (what scan-to-scan errors do: residual motion, timing, per-scan association);
// - the association spread: the solutions with the voxel grid shifted and with the neighbouring
//   root sizes (what the association choice does);
// - the consider term: the sensitivity of the solution to errors common to every keyframe (a
//   lidar's range offset and range scale), J Sigma_theta J^T, which no resampling can see.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "rigcal/core/cluster.h"
#include "rigcal/core/observations.h"
#include "rigcal/core/se3.h"

namespace rigcal {

/// Settings of the uncertainty step (config keys uncertainty.*, docs/config.md).
struct UncertaintySettings {
  bool enabled = true;             ///< false: the reported covariance is the point-noise covering only
  int jackknife_blocks = 6;        ///< contiguous keyframe blocks left out one at a time (0: no jackknife) [-]
  /// Grid shifts of the association spread, as fractions of the root voxel along x = y = z [-].
  std::vector<double> grid_shifts = {0.5};
  /// Root voxel sizes of the association spread, as factors of the finest round's [-].
  std::vector<double> root_size_factors = {0.75, 1.5};
  /// 1-sigma of the errors common to every keyframe of a lidar (consider term; 0 leaves it out).
  double consider_range_offset_m = 0.005;  ///< range offset [m]
  double consider_range_scale = 3e-4;      ///< range scale [-]
  double consider_elevation_deg = 0.01;    ///< elevation offset of every beam (a cone about the lidar's z) [deg]
  double consider_azimuth_deg = 0.01;      ///< azimuth offset of every beam (a turn about the lidar's z) [deg]
  int resolve_iterations = 8;      ///< LM iterations of the warm-started reference re-solve [-]

  /// False (with the reason in *why when given) if a field is out of range.
  bool isValid(std::string* why = nullptr) const;
};

/// Difference of two rigs' free extrinsics, stacked per free lidar: boxminus(T_b, T_a) (the [+]
/// tangent of b about a). index[k] is lidar k's first row (-1: fixed), n the total size.
Eigen::VectorXd extrinsicDifference(const std::vector<SE3>& T_B_L_a, const std::vector<SE3>& T_B_L_b,
                                    const std::vector<int>& index, Eigen::Index n);

/// Delete-a-group jackknife covariance of G solutions x_g, each given as its difference to a common
/// reference: (G - 1) / G sum_g (x_g - mean)(x_g - mean)^T. Empty input: empty matrix.
Eigen::MatrixXd jackknifeCovariance(const std::vector<Eigen::VectorXd>& deltas);

/// Spread of alternative solutions about the reference: (1 / n) sum d d^T. Empty: empty matrix.
Eigen::MatrixXd spreadCovariance(const std::vector<Eigen::VectorXd>& deltas);

/// Consider covariance sum_j s_j s_j^T of the solution's responses s_j = x(theta_j = sigma_j) - x(0)
/// to each common error at its 1-sigma (first order: J_x_theta Sigma_theta J_x_theta^T with the
/// errors independent). Empty: empty matrix.
Eigen::MatrixXd considerCovariance(const std::vector<Eigen::VectorXd>& responses);

/// Errors common to every beam of a lidar (the consider parameters).
struct IntrinsicError {
  double range_offset_m = 0.0;  ///< reported range (1 + scale) r + offset [m]
  double range_scale = 0.0;     ///< [-]
  double elevation_rad = 0.0;   ///< every ray reported this much lower than it left [rad]
  double azimuth_rad = 0.0;     ///< every ray reported this much further about z [rad]
};

/// A cluster (lidar frame) as the lidar would report it under the error. Exact for the scale
/// (P -> (1+s)^2 P, v -> (1+s) v) and the azimuth (a rotation about z); the offset moves every
/// point along, and the elevation turns it about z x u, with u the direction of the cluster's
/// centroid (first order in the cluster's angular size).
PointCluster intrinsicErrorCluster(const PointCluster& cluster, const IntrinsicError& error);

/// The features with lidar k's clusters under intrinsicErrorCluster.
Features withIntrinsicError(const Features& features, int lidar, const IntrinsicError& error);

/// The features without the observations of the keyframes with drop[j] != 0; features left with
/// fewer than two observations are removed.
Features withoutKeyframes(const Features& features, const std::vector<char>& drop);

/// The covariance that covers every term (coveringCovariance in turn; `base` positive definite,
/// empty terms skipped).
Eigen::MatrixXd coveringOf(const Eigen::MatrixXd& base, const std::vector<Eigen::MatrixXd>& terms);

}  // namespace rigcal

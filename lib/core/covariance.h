// Per-lidar extrinsic covariance and observability (DESIGN.md "Covariance", "Observability";
// BALM2 section III-G, eq. 43-52).
//
// Every covariance is of the left [+] tangent [rx ry rz tx ty tz] (rad, m) in the base frame:
// T_true = T_est [+] d. The marginal of one extrinsic is taken over all base poses and the other
// extrinsics through the Schur complement of the joint information.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "core/calibration_result.h"
#include "core/rig.h"

namespace rigcal {

struct CovarianceSettings {
  /// Limits of a trustworthy extrinsic: a 1-sigma above either makes the lidar `degenerate`.
  double max_stddev_rotation_deg = 0.1;   ///< [deg]
  double max_stddev_translation_m = 0.01; ///< [m]
  /// Eigenvalues of the limit-scaled information below this fraction of the largest are
  /// unobservable. Measured: unobservable directions (field, corridor) sit at <= 4e-7 of the top,
  /// the weakest observable direction of healthy sweeps and of the degenerate scenes at >= 4e-4.
  double relative_eigen_floor = 1e-5;
};

/// Variance of a direction the data does not constrain at all, in units of the squared limit.
inline constexpr double kUnobservableVariance = 1e6;

/// Joint information of the free blocks for the Laplace form: sum_i w_i H_i / (2 sigma_i^2),
/// sigma_i the feature's noise sigma (cost = sum of squared distances, so Sigma = 2 sigma^2 H^-1).
Eigen::MatrixXd laplaceInformation(const RigProblem& problem, const RigState& state);

/// Covariance of all free blocks from their information, in the parameterisation scaled by the
/// limits (each block's [rot; trans] divided by the rotation / translation limit) so that rotation
/// and translation are compared fairly: scaled eigenvalues below relative_eigen_floor times the
/// largest are unobservable directions and get variance kUnobservableVariance (scaled units,
/// i.e. a 1-sigma of 1000 times the limit). The marginal of one block over everything else is
/// its 6x6 diagonal block (Schur complement of the joint information).
Eigen::MatrixXd covarianceFromInformation(const Eigen::MatrixXd& information,
                                          const CovarianceSettings& settings = {});

/// The 6x6 block of a covariance at parameter index `index`.
Mat6 marginalBlock(const Eigen::MatrixXd& covariance, int index);

/// Joint 12x12 covariance of the blocks at index_a and index_b.
Eigen::Matrix<double, 12, 12> jointBlock(const Eigen::MatrixXd& covariance, int index_a, int index_b);

/// Covariance of T_a_b = T_B_a^-1 T_B_b (left [+] in frame a) from the joint covariance of the two
/// extrinsics (blocks a then b, each left [+] in B). First order: d_ab = Ad(T_B_a^-1) (e_b - e_a).
Mat6 relativeCovariance(const SE3& T_B_a, const Eigen::Matrix<double, 12, 12>& joint);

/// Observability of one extrinsic from its covariance against the limits.
Observability analyseObservability(const Mat6& covariance, const CovarianceSettings& settings);

}  // namespace rigcal

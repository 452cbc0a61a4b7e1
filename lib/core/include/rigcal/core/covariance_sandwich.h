// Sandwich covariance of the rig BA (BALM2 eq. 47-52, Supplementary II-F eq. 129-150).
//
// The estimate x* zeroes the gradient J_x(x*, C) of the (robust-weighted) cost. To first order in
// the cluster-coordinate noise dc_c (eq. 45-46), 0 = J_x + H dx + sum_c L_c dc_c with
// L_c = dJ_x / dc_c (eq. 141-147), so dx = -H^-1 sum_c L_c dc_c (eq. 51, 148) and
//   Sigma_x = H^-1 B H^-1,  B = sum_c L_c Sigma_c L_c^T  (eq. 52, 149),
// Sigma_c the 9x9 noise moment of cluster c (ClusterNoise, eq. 150). Unlike the Laplace form
// 2 sigma^2 H^-1 this holds for any per-point noise model (range/angle, per-lidar levels).
//
// c = [vech(P); v] of the cluster coordinate in its lidar frame, vech(P) = [P_xx P_xy P_xz P_yy
// P_yz P_zz] (ClusterNoise's order; an off-diagonal entry moves both symmetric elements).
// Covariances are of the left [+] tangent of the free blocks (RigProblem's layout), as in
// covariance.h.
#pragma once

#include <Eigen/Core>

#include "rigcal/core/cluster.h"
#include "rigcal/core/covariance.h"
#include "rigcal/core/rig.h"

namespace rigcal {

/// The middle of the sandwich, B = sum_c L_c Sigma_c L_c^T over every used cluster (eq. 149),
/// numParameters x numParameters [m^4 per unit tangent^2, the square of the gradient's units].
/// Cost per feature O(V^2) in its V clusters: L_c = (E_c + Phi) T_c, with E_c the direct
/// derivative of cluster c's own gradient block, Phi the derivative of every block through the
/// merged cluster and T_c the lidar-to-world map of the coordinate (Theorem 1).
Eigen::MatrixXd sandwichMeat(const RigProblem& problem, const RigState& state);

/// H^-1 B H^-1 (numParameters x numParameters) with the pseudo-inverse of H as
/// covarianceFromInformation: in the limit-scaled parameterisation, eigen-directions of H below
/// relative_eigen_floor of the largest are unobservable and get variance kUnobservableVariance
/// (scaled units). An observation whose noise moment is all zero enters the meat with the
/// isotropic moment of its lidar's noise_sigma_m (isotropicClusterNoise).
Eigen::MatrixXd sandwichFromHessian(const Eigen::MatrixXd& hessian, const Eigen::MatrixXd& meat,
                                    const CovarianceSettings& settings = {});

/// L_c of one observation (feature i, its observation index o): d J_x / d c, numParameters x 9,
/// J_x the weighted chained gradient of RigProblem::linearize. Zero when the observation is not
/// used (lidar excluded, feature with fewer than two used clusters). For tests and diagnostics.
Eigen::MatrixXd gradientClusterJacobian(const RigProblem& problem, const RigState& state,
                                        int feature, int observation);

/// Noise moment of a cluster whose points all have covariance sigma^2 I: sum_k B_k B_k^T sigma^2
/// depends on the points only through (P, v, N), so it needs no points.
ClusterNoise isotropicClusterNoise(const PointCluster& cluster, double sigma_m);

}  // namespace rigcal

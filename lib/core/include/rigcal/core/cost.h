// The eigenvalue cost of one feature and its closed-form derivatives (BALM2 eq. 22, 25, Theorem 4).
//
// A feature is observed by V clusters given in the world frame, W_v = G_v C_v G_v^T (Theorem 1).
// Its cost is c = N * sum_{l in S} lambda_l(A(sum_v W_v)) (eq. 16, 22) with S = {lambda_3} for a plane
// and {lambda_2, lambda_3} for an edge: the sum of squared point-to-feature distances [m^2].
// Derivatives are with respect to a left perturbation of each virtual pose G_v in the world frame,
// G_v [+] d_v = (Exp(d_r) R, Exp(d_r) t + d_t) (eq. 27), so J is 1 x 6V and H is 6V x 6V.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "rigcal/core/cluster.h"
#include "rigcal/core/observations.h"

namespace rigcal {

/// J and H of one feature. H has the structure of Theorem 4 (eq. 31): per-pose blocks plus a
/// low-rank part, H = blockdiag(D_v) + U diag(s) U^T, which the rig problem chains cheaply.
struct FeatureDerivatives {
  double cost = 0.0;                 ///< N * sum lambda_l [m^2]
  Eigen::VectorXd J;                 ///< 6V gradient [J_cost_pose(v)]
  std::vector<Mat6> D;               ///< V diagonal blocks of H
  Eigen::MatrixXd U;                 ///< 6V x r low-rank factor of H
  Eigen::VectorXd s;                 ///< r weights of the low-rank part

  /// The full 6V x 6V Hessian (tests and small problems).
  Eigen::MatrixXd denseHessian() const;
};

/// Eigenvalue gaps below this (relative to lambda_1) are treated as repeated: the eigenvalue is
/// not twice differentiable there, so the gap term of eq. 31 is dropped instead of producing Inf.
inline constexpr double kRepeatedEigenvalueGap = 1e-12;

/// Cost of a feature from its merged world cluster (0 for an empty cluster).
double featureCost(FeatureKind kind, const PointCluster& merged_world);

/// Cost, J and (when with_hessian) H of a feature from its world clusters (all non-empty; empty
/// clusters contribute nothing, eq. 40, and the caller leaves them out).
///
/// The clusters may be given in a frame W' = W - origin (a translation of the world to a point near
/// the feature): raw moments near the feature keep ~log10(|p_W|^2 / extent^2) more digits. J and H
/// are still returned for left perturbations in W: with d'_t = d_t + Exp(d_r) origin - origin,
/// J = L^T J', H = L^T H' L + the second-order term of Exp(d_r) origin, L = [[I, 0], [-[o]x, I]].
FeatureDerivatives featureDerivatives(FeatureKind kind, const std::vector<PointCluster>& world,
                                      bool with_hessian = true, const Vec3& origin = Vec3::Zero());

}  // namespace rigcal

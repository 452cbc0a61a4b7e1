// Reference solvers for tests and benchmarks: weighted Umeyama/SVD with the determinant correction
// (Cayley paper eq. 44-45) in any dimension, and Horn's 4x4 symmetric eigen-solver quaternion method
// for 3-D. rigcal's pairwise steps use FS3R or the Cayley solver; these stay the yardstick.
#pragma once

#include "rigcal/core/registration/rigid3.h"

#include <Eigen/Core>

namespace rigcal::registration {

/// n-D rigid transform target = R * source + t.
struct RigidN {
  Eigen::MatrixXd R;  ///< n x n, in SO(n)
  Eigen::VectorXd t;  ///< n [m]
  Status status = Status::kInvalidInput;
};

/// Rotation maximising tr(R H^T) for H = sum a_i b~_i r~_i^T: R = U diag(1, .., 1, det(U V^T)) V^T
/// with H = U S V^T (eq. 44). Works for any n; rank-deficient H gives one of the optimal rotations.
Eigen::MatrixXd umeyamaRotation(const Eigen::MatrixXd& H);
Mat3 umeyamaRotation3(const Mat3& H);

/// Weighted Umeyama/SVD registration in n-D (columns are points). weights: empty = equal.
/// estimate_translation = false fits a rotation only about the origin (no centring).
RigidN umeyama(const Eigen::MatrixXd& source, const Eigen::MatrixXd& target,
               const Eigen::VectorXd& weights = Eigen::VectorXd(), bool estimate_translation = true);

/// 3-D weighted Umeyama/SVD.
Rigid3 umeyama3(const Eigen::Matrix3Xd& source, const Eigen::Matrix3Xd& target,
                const Eigen::VectorXd& weights = Eigen::VectorXd());

/// Horn (1987): the unit quaternion is the eigenvector of the largest eigenvalue of the 4x4
/// symmetric matrix built from H (FS3R eq. 6), found with Eigen's SelfAdjointEigenSolver.
Mat3 hornRotation3(const Mat3& H);
Rigid3 horn3(const Eigen::Matrix3Xd& source, const Eigen::Matrix3Xd& target,
             const Eigen::VectorXd& weights = Eigen::VectorXd());

/// The 4x4 symmetric matrix W of FS3R eq. 2 / G of eq. 6 for cross-covariance H (shared by FS3R
/// and Horn). Its top eigenvector q = (q0, q1, q2, q3) gives R through quaternionToRotation.
Mat4 fs3rW(const Mat3& H);

/// Rotation of FS3R's quaternion convention: C = (q0^2 - |v|^2) I + 2 v v^T - 2 q0 [v]x,
/// v = (q1, q2, q3) (the attitude/DCM convention of the paper), for unit or non-unit q.
Mat3 quaternionToRotation(const Eigen::Vector4d& q);

}  // namespace rigcal::registration

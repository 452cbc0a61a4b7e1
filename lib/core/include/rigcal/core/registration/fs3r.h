// FS3R: fast symbolic 3-D registration (Wu, Liu, Zhou, Li, IEEE T-ASE 2020, Algorithm 1,
// eq. 2-25). The optimal quaternion is the top eigenvector of the 4x4 symmetric W(H) (eq. 2/6);
// its eigenvalue comes from the symbolic root of the quartic (eq. 4-18), the eigenvector from
// row operations / cofactors of W - lambda I (eq. 19-20), no iterative eigen-solver.
#pragma once

#include "rigcal/core/registration/rigid3.h"

#include <Eigen/Core>

namespace rigcal::registration {

struct Fs3rSettings {
  /// xi of Algorithm 1 step 5: below it |tau_2| or T_2 select the degenerate eigenvalue branch
  /// (eq. 21-25). Relative: H is scaled to unit Frobenius norm first, so tau_1 = -2 [-].
  double degenerate_tolerance = 1e-10;
  /// Newton steps on the quartic (eq. 4) after the symbolic root; each costs ~10 flops. 0 is the
  /// paper's Algorithm 1 verbatim; 2 (default) takes lambda_max to full double precision [-].
  int newton_polish_steps = 2;
  /// The eigenvector is taken as the largest column of adj(W - lambda I) (eq. 20 is column 4).
  /// When even that is below this (relative to 1) the top eigenvalue is double (collinear
  /// points): any vector of the 2-D null space is optimal and one is returned, status degenerate [-].
  double null_space_tolerance = 1e-10;
  /// In the degenerate branch, a gap of the two largest eigenvalues of W below this (relative to
  /// ||H||_F) reports status degenerate: the rotation about the common line is unobservable [-].
  double double_eigenvalue_tolerance = 1e-7;
};

struct Fs3rRotation {
  Mat3 R = Mat3::Identity();  ///< R_target_source
  Eigen::Vector4d q = Eigen::Vector4d(1, 0, 0, 0);  ///< (q0, q1, q2, q3), FS3R convention
  double lambda_max = 0.0;    ///< largest eigenvalue of W(H), in units of ||H||_F [-]
  bool degenerate_branch = false;  ///< eq. 21-25 branch taken for lambda_max
  bool double_eigenvalue = false;  ///< 2-D optimal set (collinear points)
  Status status = Status::kInvalidInput;
};

/// Rotation part from the cross-covariance H = sum a_i b~_i r~_i^T (Algorithm 1 steps 3-7).
Fs3rRotation fs3rRotation(const Mat3& H, const Fs3rSettings& settings = {});

/// Full solve from a cross-covariance, and from corresponding points (columns, weights empty =
/// equal). Returns T_target_source with target = R source + t.
Rigid3 fs3r(const CrossCovariance3& cc, const Fs3rSettings& settings = {});
Rigid3 fs3r(const Eigen::Matrix3Xd& source, const Eigen::Matrix3Xd& target,
            const Eigen::VectorXd& weights = Eigen::VectorXd(), const Fs3rSettings& settings = {});

}  // namespace rigcal::registration

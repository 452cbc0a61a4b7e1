// The SE(n) -> SO(n+1) map of the Cayley paper (eq. 48), its inverse, and the orthonormalisation
// through the registration solver (eq. 49-51). Hand-eye (AX = XB) builds on these: an SE(3)
// motion becomes an SO(4) rotation, where AX = XB is a rotation-only registration.
#pragma once

#include <Eigen/Core>

#include "rigcal/core/registration/cayley.h"

namespace rigcal::registration {

/// eq. 48: F(T) = [[R, eps t], [-eps t^T R, 1]] for T = (R, t) in SE(n). Not orthogonal; the
/// defect is O(eps^2 |t|^2). eps [1/m] makes eps t dimensionless; choose eps |t| << 1.
Eigen::MatrixXd seToSoMatrix(const Eigen::MatrixXd& R, const Eigen::VectorXd& t, double eps);

/// eq. 49-51: the rotation X in SO(k) maximising tr(X A^T), found by registering the columns of A
/// onto the unit basis with the Cayley solver (rotation only, equal weights). Status degenerate
/// when A is rank-deficient by two or more.
struct Orthonormalised {
  Eigen::MatrixXd X;
  Status status = Status::kInvalidInput;
};
Orthonormalised orthonormalise(const Eigen::MatrixXd& A, const CayleySettings& settings = {});

/// F followed by the orthonormalisation: the SO(n+1) image of T.
Eigen::MatrixXd seToSo(const Eigen::MatrixXd& R, const Eigen::VectorXd& t, double eps);

/// Inverse of seToSo. With x the last column of X: t = x_{1..n} / (eps x_{n+1}) exactly, and
/// with A the top-left block, R = A - c t t^T A / ((1 + c) |t|^2), c = 1/sqrt(1 + eps^2 |t|^2) - 1,
/// which undoes the polar factor (I + eps^2 u u^T)^{-1/2} of eq. 49 exactly for X = seToSo(T).
/// For any other X in SO(n+1) (e.g. an interpolated one) R is then projected onto SO(n).
struct SePose {
  Eigen::MatrixXd R;
  Eigen::VectorXd t;
};
SePose soToSe(const Eigen::MatrixXd& X, double eps);

}  // namespace rigcal::registration

#include "rigcal/core/registration/se_n_map.h"

#include <algorithm>
#include <cmath>

namespace rigcal::registration {

Eigen::MatrixXd seToSoMatrix(const Eigen::MatrixXd& R, const Eigen::VectorXd& t, double eps) {
  const Eigen::Index n = R.rows();
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(n + 1, n + 1);
  F.topLeftCorner(n, n) = R;                               // eq. 48
  F.topRightCorner(n, 1) = eps * t;
  F.bottomLeftCorner(1, n) = -eps * t.transpose() * R;
  F(n, n) = 1.0;
  return F;
}

Orthonormalised orthonormalise(const Eigen::MatrixXd& A, const CayleySettings& settings) {
  Orthonormalised out;
  const Eigen::Index k = A.rows();
  if (k < 2 || A.cols() != k || !A.allFinite()) return out;
  // eq. 50-51: b_j = j-th column of A, r_j = e_j; argmax tr(X A^T) = argmin sum |b_j - X r_j|^2.
  CayleySettings s = settings;
  s.estimate_translation = false;
  // Refinement converges linearly at a rate ~ the distance of A from SO(k): a few steps for
  // F(T) with eps |t| << 1, tens when eps |t| ~ 1. The tolerance ends it early.
  s.max_refinements = std::max(s.max_refinements, 60);
  const CayleyResult r = cayleyRegistration(Eigen::MatrixXd::Identity(k, k), A, {}, s);
  out.X = r.R;
  out.status = r.status;
  return out;
}

Eigen::MatrixXd seToSo(const Eigen::MatrixXd& R, const Eigen::VectorXd& t, double eps) {
  return orthonormalise(seToSoMatrix(R, t, eps)).X;
}

SePose soToSe(const Eigen::MatrixXd& X, double eps) {
  const Eigen::Index n = X.rows() - 1;
  SePose out;
  const Eigen::VectorXd x = X.col(n);
  out.t = x.head(n) / (eps * x(n));
  const Eigen::MatrixXd A = X.topLeftCorner(n, n);
  const double tt = out.t.squaredNorm();
  if (tt > 0.0) {
    const double c = 1.0 / std::sqrt(1.0 + eps * eps * tt) - 1.0;
    out.R = A - c / ((1.0 + c) * tt) * out.t * (out.t.transpose() * A);
  } else {
    out.R = A;
  }
  // Exact on the image of seToSo; elsewhere project onto SO(n) (same solver, eq. 49-51).
  const Eigen::MatrixXd defect = out.R.transpose() * out.R - Eigen::MatrixXd::Identity(n, n);
  if (defect.norm() > 1e-12) out.R = orthonormalise(out.R).X;
  return out;
}

}  // namespace rigcal::registration

#include "rigcal/core/registration/umeyama.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

namespace rigcal::registration {

Eigen::MatrixXd umeyamaRotation(const Eigen::MatrixXd& H) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::MatrixXd& U = svd.matrixU();
  const Eigen::MatrixXd& V = svd.matrixV();
  Eigen::VectorXd s = Eigen::VectorXd::Ones(H.rows());
  // eq. 44: flip the weakest singular direction when U V^T is a reflection.
  if ((U * V.transpose()).determinant() < 0.0) s(H.rows() - 1) = -1.0;
  return U * s.asDiagonal() * V.transpose();
}

Mat3 umeyamaRotation3(const Mat3& H) {
  const Eigen::JacobiSVD<Mat3> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Vec3 s = Vec3::Ones();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0) s(2) = -1.0;
  return svd.matrixU() * s.asDiagonal() * svd.matrixV().transpose();
}

RigidN umeyama(const Eigen::MatrixXd& source, const Eigen::MatrixXd& target,
               const Eigen::VectorXd& weights, bool estimate_translation) {
  RigidN out;
  const Eigen::Index n = source.rows();
  if (n < 1 || target.rows() != n || source.cols() != target.cols() || source.cols() == 0) return out;
  const Eigen::VectorXd a = normalisedWeights(weights, source.cols());
  if (a.size() == 0 || !source.allFinite() || !target.allFinite()) return out;
  Eigen::VectorXd mb = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd mr = Eigen::VectorXd::Zero(n);
  if (estimate_translation) {
    mb = target * a;
    mr = source * a;
  }
  // eq. 45 (weighted): Z = sum a_i (b_i - b_bar)(r_i - r_bar)^T.
  const Eigen::MatrixXd Z =
      (target.colwise() - mb) * a.asDiagonal() * (source.colwise() - mr).transpose();
  out.R = umeyamaRotation(Z);
  out.t = mb - out.R * mr;
  out.status = out.R.allFinite() ? Status::kOk : Status::kNumericalFailure;
  return out;
}

Rigid3 umeyama3(const Eigen::Matrix3Xd& source, const Eigen::Matrix3Xd& target,
                const Eigen::VectorXd& weights) {
  const CrossCovariance3 cc = crossCovariance(source, target, weights);
  if (!cc.valid) return {};
  return completeWithTranslation(cc, umeyamaRotation3(cc.H), Status::kOk);
}

Mat4 fs3rW(const Mat3& H) {
  // FS3R eq. 2 with H_{x k} = H(k-1, 0), H_{y k} = H(k-1, 1), H_{z k} = H(k-1, 2) (eq. 3).
  const double hx1 = H(0, 0), hy1 = H(0, 1), hz1 = H(0, 2);
  const double hx2 = H(1, 0), hy2 = H(1, 1), hz2 = H(1, 2);
  const double hx3 = H(2, 0), hy3 = H(2, 1), hz3 = H(2, 2);
  Mat4 W;
  W << hx1 + hy2 + hz3, -hy3 + hz2, -hz1 + hx3, -hx2 + hy1,
       -hy3 + hz2, hx1 - hy2 - hz3, hx2 + hy1, hx3 + hz1,
       -hz1 + hx3, hx2 + hy1, hy2 - hx1 - hz3, hy3 + hz2,
       -hx2 + hy1, hx3 + hz1, hy3 + hz2, hz3 - hy2 - hx1;
  return W;
}

Mat3 quaternionToRotation(const Eigen::Vector4d& q_in) {
  const Eigen::Vector4d q = q_in / q_in.norm();
  const Vec3 v = q.tail<3>();
  return (q(0) * q(0) - v.squaredNorm()) * Mat3::Identity() + 2.0 * v * v.transpose() -
         2.0 * q(0) * hat(v);
}

Mat3 hornRotation3(const Mat3& H) {
  const Eigen::SelfAdjointEigenSolver<Mat4> eig(fs3rW(H));
  return quaternionToRotation(eig.eigenvectors().col(3));  // eigenvalues ascending
}

Rigid3 horn3(const Eigen::Matrix3Xd& source, const Eigen::Matrix3Xd& target,
             const Eigen::VectorXd& weights) {
  const CrossCovariance3 cc = crossCovariance(source, target, weights);
  if (!cc.valid) return {};
  return completeWithTranslation(cc, hornRotation3(cc.H), Status::kOk);
}

}  // namespace rigcal::registration

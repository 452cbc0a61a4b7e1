#include "rigcal/core/cluster.h"

namespace rigcal {

PointCluster PointCluster::fromPoints(const Eigen::Ref<const Eigen::Matrix3Xd>& points) {
  PointCluster c;
  const Eigen::Index n = points.cols();
  if (n == 0) return c;
  const Vec3 ref = points.col(0);
  Mat3 Pq = Mat3::Zero();
  Vec3 vq = Vec3::Zero();
  for (Eigen::Index i = 0; i < n; ++i) {
    const Vec3 q = points.col(i) - ref;
    Pq.noalias() += q * q.transpose();
    vq += q;
  }
  // sum (q + r)(q + r)^T = sum q q^T + vq r^T + r vq^T + n r r^T
  c.N = static_cast<double>(n);
  c.P = Pq + vq * ref.transpose() + ref * vq.transpose() + c.N * ref * ref.transpose();
  c.v = vq + c.N * ref;
  return c;
}

void PointCluster::add(const Vec3& p) {
  P.noalias() += p * p.transpose();
  v += p;
  N += 1.0;
}

PointCluster& PointCluster::operator+=(const PointCluster& other) {
  P += other.P;
  v += other.v;
  N += other.N;
  return *this;
}

PointCluster PointCluster::transformed(const SE3& T) const {
  // T C T^T written out in blocks: P' = R P R^T + R v t^T + t v^T R^T + N t t^T, v' = R v + N t.
  const Mat3& R = T.linear();
  const Vec3 t = T.translation();
  const Vec3 Rv = R * v;
  PointCluster out;
  out.P = R * P * R.transpose() + Rv * t.transpose() + t * Rv.transpose() + N * t * t.transpose();
  out.v = Rv + N * t;
  out.N = N;
  return out;
}

Mat4 PointCluster::matrix() const {
  Mat4 C;
  C.topLeftCorner<3, 3>() = P;
  C.topRightCorner<3, 1>() = v;
  C.bottomLeftCorner<1, 3>() = v.transpose();
  C(3, 3) = N;
  return C;
}

Mat3 PointCluster::scatter() const {
  const Vec3 m = v / N;
  return P / N - m * m.transpose();
}

Mat3 PointNoiseModel::covariance(const Vec3& p_L) const {
  const double r = p_L.norm();
  if (r <= 0.0) return Mat3::Identity() * range_sigma_m * range_sigma_m;
  const Vec3 u = p_L / r;
  const Mat3 uuT = u * u.transpose();
  const double sa = r * angle_sigma_rad;
  return range_sigma_m * range_sigma_m * uuT + sa * sa * (Mat3::Identity() - uuT);
}

void ClusterNoise::add(const Vec3& p, const Mat3& Sigma_p) {
  // Row (a,b) of B: d(dP_ab)/d(dp) = e_a p_b + p_a e_b; rows 6..8: d(dv)/d(dp) = I.
  Eigen::Matrix<double, 9, 3> B = Eigen::Matrix<double, 9, 3>::Zero();
  for (int r = 0; r < 6; ++r) {
    const int a = kVechRow[r], b = kVechCol[r];
    B(r, a) += p(b);
    B(r, b) += p(a);
  }
  B.bottomRows<3>().setIdentity();
  covariance.noalias() += B * Sigma_p * B.transpose();
}

}  // namespace rigcal

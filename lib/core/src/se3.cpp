#include "rigcal/core/se3.h"

#include <cmath>

namespace rigcal {

Mat3 hat(const Vec3& w) {
  Mat3 W;
  W << 0.0, -w.z(), w.y(),
       w.z(), 0.0, -w.x(),
       -w.y(), w.x(), 0.0;
  return W;
}

namespace {
// sin(x)/x, (1-cos x)/x^2 and (x - sin x)/x^3 with Taylor series where the closed form cancels.
double sinc(double x) { return std::abs(x) < 1e-4 ? 1.0 - x * x / 6.0 : std::sin(x) / x; }
double cosc(double x) {
  return std::abs(x) < 1e-4 ? 0.5 - x * x / 24.0 : (1.0 - std::cos(x)) / (x * x);
}
double sincc(double x) {
  return std::abs(x) < 1e-3 ? 1.0 / 6.0 - x * x / 120.0 : (x - std::sin(x)) / (x * x * x);
}
}  // namespace

Mat3 expSO3(const Vec3& phi) {
  const double theta = phi.norm();
  const Mat3 K = hat(phi);
  return Mat3::Identity() + sinc(theta) * K + cosc(theta) * K * K;
}

Vec3 logSO3(const Mat3& R) {
  // Through the unit quaternion (Shepperd's method inside Eigen): no acos of a trace, so it
  // stays accurate both for tiny angles and within 1e-9 of pi.
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const Vec3 v = q.vec();
  const double n = v.norm();
  if (n < 1e-8) {
    // theta = 2 atan(n / w) = 2 n / w (1 - n^2 / (3 w^2)) + O(n^5)
    return 2.0 / q.w() * (1.0 - n * n / (3.0 * q.w() * q.w())) * v;
  }
  return 2.0 * std::atan2(n, q.w()) / n * v;
}

Mat3 leftJacobianSO3(const Vec3& phi) {
  const double theta = phi.norm();
  const Mat3 K = hat(phi);
  return Mat3::Identity() + cosc(theta) * K + sincc(theta) * K * K;
}

Mat3 leftJacobianInvSO3(const Vec3& phi) {
  const double theta = phi.norm();
  const Mat3 K = hat(phi);
  double c;  // (1/theta^2) (1 - (theta/2) cot(theta/2))
  if (theta < 1e-4) {
    c = 1.0 / 12.0 + theta * theta / 720.0;
  } else {
    const double half = 0.5 * theta;
    c = (1.0 - half * std::cos(half) / std::sin(half)) / (theta * theta);
  }
  return Mat3::Identity() - 0.5 * K + c * K * K;
}

SE3 expSE3(const Vec6& xi) {
  const Vec3 omega = xi.head<3>();
  return makeSE3(expSO3(omega), leftJacobianSO3(omega) * xi.tail<3>());
}

Vec6 logSE3(const SE3& T) {
  Vec6 xi;
  xi.head<3>() = logSO3(T.linear());
  xi.tail<3>() = leftJacobianInvSO3(xi.head<3>()) * T.translation();
  return xi;
}

SE3 leftPerturbation(const Vec6& d) { return makeSE3(expSO3(d.head<3>()), d.tail<3>()); }

SE3 boxplus(const SE3& T, const Vec6& d) {
  const Mat3 dR = expSO3(d.head<3>());
  return makeSE3(dR * T.linear(), dR * T.translation() + d.tail<3>());
}

Vec6 boxminus(const SE3& T_a, const SE3& T_b) {
  Vec6 d;
  d.head<3>() = logSO3(T_a.linear() * T_b.linear().transpose());
  d.tail<3>() = T_a.translation() - expSO3(d.head<3>()) * T_b.translation();
  return d;
}

Mat6 adjoint(const SE3& T) {
  Mat6 Ad = Mat6::Zero();
  Ad.topLeftCorner<3, 3>() = T.linear();
  Ad.bottomLeftCorner<3, 3>() = hat(T.translation()) * T.linear();
  Ad.bottomRightCorner<3, 3>() = T.linear();
  return Ad;
}

SE3 interpolate(const SE3& T_a, const SE3& T_b, double s) {
  return T_a * expSE3(s * logSE3(T_a.inverse() * T_b));
}

Mat3 rotationFromRpy(const Vec3& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()))
      .toRotationMatrix();
}

Vec3 rpyFromRotation(const Mat3& R) {
  const double pitch = std::atan2(-R(2, 0), std::hypot(R(0, 0), R(1, 0)));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return {roll, pitch, yaw};
}

SE3 makeSE3(const Mat3& R, const Vec3& t) {
  SE3 T = SE3::Identity();
  T.linear() = R;
  T.translation() = t;
  return T;
}

double rotationDistance(const SE3& T_a, const SE3& T_b) {
  return logSO3(T_a.linear().transpose() * T_b.linear()).norm();
}

double translationDistance(const SE3& T_a, const SE3& T_b) {
  return (T_a.translation() - T_b.translation()).norm();
}

}  // namespace rigcal

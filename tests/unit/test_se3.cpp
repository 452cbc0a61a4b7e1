#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "rigcal/core/se3.h"

using namespace rigcal;

namespace {
Vec3 randomUnit(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Vec3(n(rng), n(rng), n(rng)).normalized();
}
}  // namespace

TEST(Se3, ExpLogRoundTripRandom) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> angle(0.0, M_PI - 1e-6);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 phi = angle(rng) * randomUnit(rng);
    EXPECT_LT((logSO3(expSO3(phi)) - phi).norm(), 1e-12 * std::max(1.0, phi.norm()));
  }
}

TEST(Se3, ExpLogRoundTripNearZero) {
  std::mt19937 rng(2);
  for (double a : {0.0, 1e-15, 1e-12, 1e-9, 1e-6, 1e-4, 1e-3}) {
    const Vec3 phi = a * randomUnit(rng);
    const Vec3 back = logSO3(expSO3(phi));
    EXPECT_LE((back - phi).norm(), 1e-15 + 1e-12 * a) << "angle " << a;
    // The exponential agrees with the quaternion reference.
    const Mat3 R_ref = a > 0 ? Eigen::AngleAxisd(a, phi / a).toRotationMatrix() : Mat3::Identity();
    EXPECT_LT((expSO3(phi) - R_ref).norm(), 1e-15);
  }
}

TEST(Se3, ExpLogRoundTripNearPi) {
  std::mt19937 rng(3);
  for (double eps : {1e-9, 1e-10, 1e-7, 1e-5, 0.0}) {
    const Vec3 axis = randomUnit(rng);
    const Vec3 phi = (M_PI - eps) * axis;
    const Vec3 back = logSO3(expSO3(phi));
    if (eps > 0.0) {
      EXPECT_LT((back - phi).norm(), 1e-8) << "eps " << eps;
    } else {
      // At exactly pi, +axis and -axis are the same rotation.
      EXPECT_NEAR(back.norm(), M_PI, 1e-9);
      EXPECT_LT((expSO3(back) - expSO3(phi)).norm(), 1e-9);
    }
  }
}

TEST(Se3, SE3ExpLogRoundTrip) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int i = 0; i < 200; ++i) {
    Vec6 xi;
    xi << 0.9 * randomUnit(rng) * std::abs(u(rng)), u(rng), u(rng), u(rng);
    EXPECT_LT((logSE3(expSE3(xi)) - xi).norm(), 1e-10);
  }
  Vec6 tiny;
  tiny << 1e-10, -2e-10, 3e-11, 0.1, 0.2, 0.3;
  EXPECT_LT((logSE3(expSE3(tiny)) - tiny).norm(), 1e-14);
}

TEST(Se3, BoxplusBoxminusInverse) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int i = 0; i < 200; ++i) {
    const SE3 T = makeSE3(expSO3(2.5 * randomUnit(rng)), Vec3(u(rng), u(rng), u(rng)));
    Vec6 d;
    d << 0.5 * randomUnit(rng), u(rng), u(rng), u(rng);
    const SE3 T2 = boxplus(T, d);
    EXPECT_LT((boxminus(T2, T) - d).norm(), 1e-12);
    EXPECT_LT((T2.matrix() - (leftPerturbation(d) * T).matrix()).norm(), 1e-12);
  }
}

TEST(Se3, AdjointMapsLeftPerturbations) {
  // Ad(A) d applied on the left of A*B equals A * (B [+] d).
  std::mt19937 rng(6);
  const SE3 A = makeSE3(expSO3(Vec3(0.3, -1.2, 0.7)), Vec3(1.0, -2.0, 0.5));
  const SE3 B = makeSE3(expSO3(Vec3(-0.4, 0.2, 2.0)), Vec3(-0.3, 0.8, 3.0));
  Vec6 d;
  d << 1e-7, -2e-7, 3e-7, 4e-7, -1e-7, 2e-7;
  const SE3 lhs = boxplus(A * B, adjoint(A) * d);
  const SE3 rhs = A * boxplus(B, d);
  EXPECT_LT((lhs.matrix() - rhs.matrix()).norm(), 1e-12);
}

TEST(Se3, InterpolationEndsAndScrew) {
  const SE3 Ta = makeSE3(expSO3(Vec3(0.1, 0.2, 0.3)), Vec3(1, 2, 3));
  Vec6 xi;
  xi << 0.0, 0.0, 1.2, 0.5, 0.0, 0.3;  // a screw motion
  const SE3 Tb = Ta * expSE3(xi);
  EXPECT_LT((interpolate(Ta, Tb, 0.0).matrix() - Ta.matrix()).norm(), 1e-12);
  EXPECT_LT((interpolate(Ta, Tb, 1.0).matrix() - Tb.matrix()).norm(), 1e-12);
  EXPECT_LT((interpolate(Ta, Tb, 0.25).matrix() - (Ta * expSE3(0.25 * xi)).matrix()).norm(), 1e-12);
}

TEST(Se3, RpyRoundTrip) {
  const Vec3 rpy(0.3, -0.7, 2.9);
  EXPECT_LT((rpyFromRotation(rotationFromRpy(rpy)) - rpy).norm(), 1e-12);
  // R = Rz(yaw) Ry(pitch) Rx(roll): yaw alone rotates x towards y.
  const Vec3 x = rotationFromRpy(Vec3(0, 0, M_PI / 2)) * Vec3::UnitX();
  EXPECT_LT((x - Vec3::UnitY()).norm(), 1e-12);
}

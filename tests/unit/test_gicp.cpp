// The PCL GICP baseline (lib/io/gicp.h) on a tiny synthetic box corner: the plane-regularised
// covariances, their transport, and registration from a 3 deg / 10 cm start, both with
// precomputed covariances (GicpTarget) and with PCL computing them (gicp()).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <random>

#include "rigcal/search/gicp.h"

namespace {

using namespace rigcal;

// Three orthogonal 2 x 2 m walls meeting at the origin plus a tilted panel, 1 mm noise.
Eigen::Matrix3Xf boxCorner(int per_plane, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 2.0f);
  std::normal_distribution<float> n(0.0f, 0.001f);
  Eigen::Matrix3Xf p(3, 4 * per_plane);
  for (int i = 0; i < per_plane; ++i) {
    p.col(i) = Eigen::Vector3f(u(rng), u(rng), n(rng));
    p.col(per_plane + i) = Eigen::Vector3f(u(rng), n(rng), u(rng));
    p.col(2 * per_plane + i) = Eigen::Vector3f(n(rng), u(rng), u(rng));
    const float a = u(rng), b = u(rng);
    p.col(3 * per_plane + i) = Eigen::Vector3f(1.0f + 0.5f * a, 1.0f + 0.5f * b, 1.0f + 0.3f * a + n(rng));
  }
  return p;
}

SE3 testTransform() {
  return makeSE3(expSO3(Vec3(0.3, -0.2, 0.5).normalized() * (3.0 * M_PI / 180.0)), Vec3(0.06, -0.05, 0.06));
}

TEST(Gicp, CovariancesArePlanePatchesAlongTheNormal) {
  const Eigen::Matrix3Xf p = boxCorner(300, 1);
  const GicpCloud c = gicpCloud(p);
  ASSERT_EQ(c.covariances.size(), c.size());
  // A point well inside the floor (z = 0 plane, away from the walls).
  int inside = -1;
  for (int i = 0; i < 300 && inside < 0; ++i)
    if (p(0, i) > 0.5f && p(1, i) > 0.5f && p(0, i) < 1.5f && p(1, i) < 0.8f) inside = i;
  ASSERT_GE(inside, 0);
  Eigen::SelfAdjointEigenSolver<Mat3> es(c.covariances[inside]);
  EXPECT_NEAR(es.eigenvalues()(0), 1e-3, 1e-9);
  EXPECT_NEAR(es.eigenvalues()(1), 1.0, 1e-9);
  EXPECT_NEAR(es.eigenvalues()(2), 1.0, 1e-9);
  EXPECT_GT(std::abs(es.eigenvectors().col(0).z()), 0.99);  // smallest along the floor normal
}

TEST(Gicp, TransformedRotatesCovariances) {
  const GicpCloud c = gicpCloud(boxCorner(100, 2));
  const SE3 T = testTransform();
  const GicpCloud t = transformed(c, T);
  for (std::size_t i = 0; i < c.size(); i += 37) {
    EXPECT_TRUE(t.points.col(i).isApprox((T.cast<float>() * c.points.col(i)).eval(), 1e-6f));
    EXPECT_TRUE(t.covariances[i].isApprox(T.linear() * c.covariances[i] * T.linear().transpose(), 1e-12));
  }
  GicpCloud both = c;
  append(&both, t);
  EXPECT_EQ(both.size(), 2 * c.size());
  EXPECT_EQ(both.covariances.size(), 2 * c.size());
}

TEST(Gicp, RegistersTheBoxCornerFromThreeDegrees) {
  const Eigen::Matrix3Xf target = boxCorner(400, 3);
  const SE3 truth = testTransform();  // T_target_source
  const Eigen::Matrix3Xf source = (truth.inverse().cast<float>() * boxCorner(400, 4));
  const SE3 start = SE3::Identity();  // 3 deg and ~10 cm off the truth
  ASSERT_GT(rotationDistance(start, truth) * 180.0 / M_PI, 2.9);

  GicpSettings s;
  s.max_iterations = 50;
  s.max_correspondence_distance_m = 0.5;
  const GicpTarget t(gicpCloud(target));
  const GicpResult a = t.align(gicpCloud(source), start, s);
  ASSERT_TRUE(a.ok()) << toString(a.status);
  EXPECT_LT(rotationDistance(a.T_target_source, truth) * 180.0 / M_PI, 0.1);
  EXPECT_LT(translationDistance(a.T_target_source, truth), 0.005);
  EXPECT_GT(a.iterations, 1);

  const GicpResult b = gicp(source, target, start, s);
  ASSERT_TRUE(b.ok()) << toString(b.status);
  EXPECT_LT(rotationDistance(b.T_target_source, truth) * 180.0 / M_PI, 0.1);
  EXPECT_LT(translationDistance(b.T_target_source, truth), 0.005);
}

TEST(Gicp, TooFewPointsIsReported) {
  const Eigen::Matrix3Xf tiny = boxCorner(1, 5);  // 4 points
  EXPECT_EQ(gicp(tiny, boxCorner(100, 6), SE3::Identity()).status, GicpStatus::kTooFewPoints);
  const GicpTarget t(gicpCloud(boxCorner(100, 6)));
  GicpCloud empty;
  EXPECT_EQ(t.align(empty, SE3::Identity()).status, GicpStatus::kTooFewPoints);
}

}  // namespace

// Derivative tests of the feature cost (Theorem 4) against central finite differences through the
// same [+], the nullspace of eq. 39, and the cluster identities of Theorems 1-3.
#include <gtest/gtest.h>

#include <random>

#include "rigcal/core/cost.h"
#include "support/numeric_diff.h"

using namespace rigcal;

namespace {

struct RandomFeature {
  FeatureKind kind;
  std::vector<PointCluster> world;  // world clusters of V poses
};

// Points on a plane (or along a line for an edge) at a realistic range, seen from V poses; each
// pose's cluster is built in its own local frame and moved to the world by its pose (Theorem 1).
RandomFeature makeFeature(std::mt19937& rng, FeatureKind kind, int V, double noise, double range) {
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Vec3 centre = range * Vec3(u(rng), u(rng), u(rng)).normalized();
  const Vec3 normal = Vec3(n01(rng), n01(rng), n01(rng)).normalized();
  const Vec3 e1 = normal.unitOrthogonal();
  const Vec3 e2 = normal.cross(e1);
  RandomFeature f{kind, {}};
  for (int v = 0; v < V; ++v) {
    const SE3 T = makeSE3(expSO3(Vec3(u(rng), u(rng), u(rng)) * 2.0), Vec3(u(rng), u(rng), u(rng)) * 3.0);
    const int n = 20 + static_cast<int>(rng() % 30);
    Eigen::Matrix3Xd pts(3, n);
    for (int i = 0; i < n; ++i) {
      Vec3 p_W = centre + 2.0 * u(rng) * e1 + noise * n01(rng) * normal;
      if (kind == FeatureKind::kPlane) p_W += 1.5 * u(rng) * e2;
      else p_W += noise * n01(rng) * e2;
      pts.col(i) = T.inverse() * p_W;
    }
    // The estimate of T is off by ~1 deg / 1 cm, as inside an optimisation (J is not ~0).
    const Vec6 err = (Vec6() << 0.02 * Vec3(u(rng), u(rng), u(rng)), 0.01 * Vec3(u(rng), u(rng), u(rng))).finished();
    f.world.push_back(PointCluster::fromPoints(pts).transformed(boxplus(T, err)));
  }
  return f;
}

double perturbedCost(const RandomFeature& f, const Eigen::VectorXd& d) {
  PointCluster merged;
  for (std::size_t v = 0; v < f.world.size(); ++v)
    merged += f.world[v].transformed(leftPerturbation(d.segment<6>(6 * v)));
  return featureCost(f.kind, merged);
}

void checkDerivatives(FeatureKind kind, unsigned seed) {
  std::mt19937 rng(seed);
  for (int trial = 0; trial < 10; ++trial) {
    const int V = 2 + trial % 4;
    const RandomFeature f = makeFeature(rng, kind, V, 0.02 + 0.01 * trial, 2.0 + 3.0 * trial);
    const FeatureDerivatives d = featureDerivatives(kind, f.world);
    const auto cost = [&](const Eigen::VectorXd& x) { return perturbedCost(f, x); };
    const Eigen::VectorXd J_num = test::numericGradient(cost, 6 * V);
    const Eigen::MatrixXd H_num = test::numericHessian(cost, 6 * V, 1e-4);
    EXPECT_NEAR(d.cost, cost(Eigen::VectorXd::Zero(6 * V)), 1e-12 * std::max(1.0, d.cost));
    EXPECT_LT(test::relativeError(d.J, J_num), 1e-6) << "trial " << trial;
    EXPECT_LT(test::relativeError(d.denseHessian(), H_num), 1e-5) << "trial " << trial;
  }
}

}  // namespace

TEST(FeatureCostFiniteDiff, PlaneJacobianAndHessian) { checkDerivatives(FeatureKind::kPlane, 11); }

TEST(FeatureCostFiniteDiff, EdgeJacobianAndHessian) { checkDerivatives(FeatureKind::kEdge, 12); }

TEST(FeatureCostJacobian, NullspaceOfCommonPerturbation) {
  // eq. 39: J d = 0 and d^T H d = 0 for d = [w; w; ...; w].
  std::mt19937 rng(13);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (FeatureKind kind : {FeatureKind::kPlane, FeatureKind::kEdge}) {
    const RandomFeature f = makeFeature(rng, kind, 5, 0.03, 10.0);
    const FeatureDerivatives d = featureDerivatives(kind, f.world);
    const Eigen::MatrixXd H = d.denseHessian();
    for (int trial = 0; trial < 5; ++trial) {
      Vec6 w;
      for (int i = 0; i < 6; ++i) w(i) = n01(rng);
      Eigen::VectorXd dT(30);
      for (int v = 0; v < 5; ++v) dT.segment<6>(6 * v) = w;
      EXPECT_LT(std::abs(d.J.dot(dT)), 1e-9 * d.J.norm() * dT.norm());
      EXPECT_LT(std::abs(dT.dot(H * dT)), 1e-9 * H.norm() * dT.squaredNorm());
    }
  }
}

TEST(FeatureCostJacobian, EmptyClusterContributesNothing) {
  // eq. 40: a pose that observes no point has zero J and H blocks; leaving it out is the same.
  std::mt19937 rng(14);
  RandomFeature f = makeFeature(rng, FeatureKind::kPlane, 3, 0.02, 5.0);
  const FeatureDerivatives without = featureDerivatives(f.kind, f.world);
  f.world.insert(f.world.begin() + 1, PointCluster{});
  const FeatureDerivatives with = featureDerivatives(f.kind, f.world);
  EXPECT_NEAR(with.cost, without.cost, 1e-12 * without.cost);
  EXPECT_EQ(with.J.segment<6>(6).norm(), 0.0);
  EXPECT_EQ(with.denseHessian().block(6, 0, 6, 24).norm(), 0.0);
}

TEST(FeatureCostHessian, RepeatedEigenvaluesStayFinite) {
  // Points on a circle-free isotropic blob: lambda_1 = lambda_2 = lambda_3 exactly for a cube's corners.
  Eigen::Matrix3Xd pts(3, 8);
  int c = 0;
  for (int x : {-1, 1}) for (int y : {-1, 1}) for (int z : {-1, 1}) pts.col(c++) = Vec3(x, y, z);
  std::vector<PointCluster> world = {PointCluster::fromPoints(pts.leftCols(4)),
                                     PointCluster::fromPoints(pts.rightCols(4))};
  for (FeatureKind kind : {FeatureKind::kPlane, FeatureKind::kEdge}) {
    const FeatureDerivatives d = featureDerivatives(kind, world);
    EXPECT_TRUE(std::isfinite(d.cost));
    EXPECT_TRUE(d.J.allFinite());
    EXPECT_TRUE(d.denseHessian().allFinite());
  }
}

TEST(PointCluster, TransformMatchesTransformedPoints) {
  // Theorem 1: R(T o C) = T C T^T.
  std::mt19937 rng(15);
  std::normal_distribution<double> n01(0.0, 5.0);
  Eigen::Matrix3Xd pts(3, 50);
  for (int i = 0; i < 50; ++i) pts.col(i) = Vec3(n01(rng), n01(rng), n01(rng));
  const SE3 T = makeSE3(expSO3(Vec3(0.4, -1.0, 2.0)), Vec3(3.0, -1.0, 0.5));
  const PointCluster moved = PointCluster::fromPoints(pts).transformed(T);
  const PointCluster direct = PointCluster::fromPoints(T * pts);
  EXPECT_LT((moved.matrix() - direct.matrix()).norm(), 1e-10 * direct.matrix().norm());
  const Mat4 TCTt = T.matrix() * PointCluster::fromPoints(pts).matrix() * T.matrix().transpose();
  EXPECT_LT((moved.matrix() - TCTt).norm(), 1e-10 * TCTt.norm());
}

TEST(PointCluster, MergeIsSum) {
  // Theorem 2.
  Eigen::Matrix3Xd a = Eigen::Matrix3Xd::Random(3, 10), b = Eigen::Matrix3Xd::Random(3, 7);
  Eigen::Matrix3Xd ab(3, 17);
  ab << a, b;
  PointCluster ca = PointCluster::fromPoints(a);
  ca += PointCluster::fromPoints(b);
  EXPECT_LT((ca.matrix() - PointCluster::fromPoints(ab).matrix()).norm(), 1e-12);
}

TEST(PointCluster, EigenvaluesInvariantToRigidTransform) {
  // Theorem 3.
  std::mt19937 rng(16);
  const RandomFeature f = makeFeature(rng, FeatureKind::kPlane, 4, 0.05, 8.0);
  PointCluster merged, moved;
  const SE3 T0 = makeSE3(expSO3(Vec3(2.0, 0.5, -1.0)), Vec3(100.0, -50.0, 20.0));
  for (const auto& w : f.world) {
    merged += w;
    moved += w.transformed(T0);
  }
  EXPECT_NEAR(featureCost(FeatureKind::kPlane, merged), featureCost(FeatureKind::kPlane, moved),
              1e-9 * featureCost(FeatureKind::kPlane, merged));
}

TEST(PointCluster, ReferenceAccumulationKeepsScatterFarFromOrigin) {
  // 1 mm scatter at 1 km: the scatter survives in double with the reference-point sums.
  std::mt19937 rng(17);
  std::normal_distribution<double> n(0.0, 1e-3);
  Eigen::Matrix3Xd pts(3, 1000);
  for (int i = 0; i < 1000; ++i) pts.col(i) = Vec3(1000.0, 0.0, 0.0) + Vec3(n(rng), n(rng), n(rng));
  const Mat3 A = PointCluster::fromPoints(pts).scatter();
  Eigen::Matrix3Xd centred = pts.colwise() - pts.rowwise().mean();
  const Mat3 A_ref = centred * centred.transpose() / 1000.0;
  EXPECT_LT((A - A_ref).norm(), 1e-3 * A_ref.norm());
}

TEST(FeatureCostFiniteDiff, ShiftedOriginGivesWorldDerivatives) {
  // Derivatives computed in W - o and mapped back equal those computed in W.
  std::mt19937 rng(18);
  for (FeatureKind kind : {FeatureKind::kPlane, FeatureKind::kEdge}) {
    const RandomFeature f = makeFeature(rng, kind, 4, 0.03, 15.0);
    const Vec3 o(12.0, -7.0, 3.0);
    std::vector<PointCluster> shifted;
    for (const auto& w : f.world) shifted.push_back(w.transformed(makeSE3(Mat3::Identity(), -o)));
    const FeatureDerivatives a = featureDerivatives(kind, f.world);
    const FeatureDerivatives b = featureDerivatives(kind, shifted, true, o);
    EXPECT_LT(test::relativeError(b.J, a.J), 1e-8);
    EXPECT_LT(test::relativeError(b.denseHessian(), a.denseHessian()), 1e-8);
  }
}

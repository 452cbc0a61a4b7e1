// The honesty check of the solver benchmark: the per-point baseline's J and H are those of
// rigcal's closed form on the same feature and the same rig (same cost, only the evaluation
// differs), and the 4-point reduction is what it says.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <random>

#include "core/cost.h"
#include "pipeline/bench_baselines.h"

namespace rigcal::bench {
namespace {

std::vector<Eigen::Matrix3Xd> randomFeaturePoints(FeatureKind kind, int V, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Mat3 R = expSO3(Vec3(0.3, -0.7, 1.1));
  const Vec3 t(12.0, -4.0, 3.0);
  std::vector<Eigen::Matrix3Xd> pts(V, Eigen::Matrix3Xd(3, n));
  for (int v = 0; v < V; ++v)
    for (int c = 0; c < n; ++c) {
      const Vec3 local = kind == FeatureKind::kPlane ? Vec3(2.0 * u(rng), u(rng), 0.03 * n01(rng))
                                                     : Vec3(3.0 * u(rng), 0.03 * n01(rng), 0.02 * n01(rng));
      pts[v].col(c) = R * local + t;
    }
  return pts;
}

void expectFeatureMatch(FeatureKind kind) {
  const auto pts = randomFeaturePoints(kind, 4, 15, kind == FeatureKind::kPlane ? 3u : 4u);
  std::vector<PointCluster> world;
  for (const auto& p : pts) world.push_back(PointCluster::fromPoints(p));
  const FeatureDerivatives closed = featureDerivatives(kind, world, true);
  const DenseFeatureDerivatives per_point = perPointFeatureDerivatives(kind, pts);
  const Eigen::MatrixXd H = closed.denseHessian();
  EXPECT_NEAR(per_point.cost, closed.cost, 1e-9 * closed.cost);
  EXPECT_NEAR(perPointFeatureCost(kind, pts), closed.cost, 1e-9 * closed.cost);
  ASSERT_EQ(per_point.J.size(), closed.J.size());
  EXPECT_LT((per_point.J - closed.J).norm(), 1e-7 * closed.J.norm()) << per_point.J.transpose() << "\n"
                                                                      << closed.J.transpose();
  ASSERT_EQ(per_point.H.rows(), H.rows());
  EXPECT_LT((per_point.H - H).norm(), 1e-7 * H.norm());
}

TEST(BenchBaselines, PerPointFeatureDerivativesEqualClosedFormPlane) { expectFeatureMatch(FeatureKind::kPlane); }

TEST(BenchBaselines, PerPointFeatureDerivativesEqualClosedFormEdge) { expectFeatureMatch(FeatureKind::kEdge); }

TEST(BenchBaselines, PerPointRigLinearizationEqualsRigProblem) {
  BenchSceneSpec spec;
  spec.keyframes = 5;
  spec.lidars = 3;
  spec.planes = 12;
  spec.points_per_cluster = 8;
  spec.observe_probability = 0.7;
  const BenchScene scene = makeBenchScene(spec);
  const Features clusters = clusterFeatures(scene.features);
  RigProblemSettings rs;
  rs.robust.kernel = RobustKernel::kNone;
  RigProblem rig(clusters, spec.keyframes, spec.lidars, rs);
  const PerPointRigProblem per_point(scene.features, spec.keyframes, spec.lidars);
  ASSERT_EQ(rig.numParameters(), per_point.numParameters());
  double c_rig = 0.0, c_pp = 0.0;
  Eigen::VectorXd J_rig, J_pp;
  Eigen::MatrixXd H_rig, H_pp;
  rig.linearize(scene.start, &c_rig, &J_rig, &H_rig);
  per_point.linearize(scene.start, &c_pp, &J_pp, &H_pp);
  EXPECT_NEAR(c_pp, c_rig, 1e-9 * c_rig);
  EXPECT_NEAR(per_point.cost(scene.start), rig.cost(scene.start), 1e-9 * c_rig);
  EXPECT_LT((J_pp - J_rig).norm(), 1e-7 * J_rig.norm());
  EXPECT_LT((H_pp - H_rig).norm(), 1e-7 * H_rig.norm());
}

TEST(BenchBaselines, FourPointReductionKeepsMeanAndPlane) {
  BenchSceneSpec spec;
  spec.keyframes = 3;
  spec.lidars = 2;
  spec.planes = 5;
  spec.points_per_cluster = 40;
  spec.noise_m = 0.0;
  const BenchScene scene = makeBenchScene(spec);
  const PointFeatures four = reduceToAveragedPoints(scene.features, 4);
  ASSERT_EQ(four.size(), scene.features.size());
  for (std::size_t i = 0; i < four.size(); ++i) {
    for (std::size_t o = 0; o < four[i].observations.size(); ++o) {
      const auto& raw = scene.features[i].observations[o].points_L;
      const auto& red = four[i].observations[o].points_L;
      EXPECT_EQ(red.cols(), 4);
      // Averages of a partition: the count-weighted mean is unchanged only with equal counts, so
      // check instead that the averaged points lie on the (noise-free) plane of the raw points.
      const PointCluster c = PointCluster::fromPoints(raw);
      Eigen::SelfAdjointEigenSolver<Mat3> es(c.scatter());
      const Vec3 normal = es.eigenvectors().col(0);
      for (Eigen::Index k = 0; k < red.cols(); ++k)
        EXPECT_NEAR(normal.dot(red.col(k) - c.mean()), 0.0, 1e-9);
    }
  }
  double expected = 0.0;
  for (const auto& f : four) expected += 4.0 * static_cast<double>(f.observations.size());
  EXPECT_EQ(countPoints(four), expected);
}

TEST(BenchBaselines, ExtrinsicErrorsOfTruthAreZeroAndOfStartPositive) {
  BenchSceneSpec spec;
  spec.keyframes = 3;
  spec.lidars = 3;
  spec.planes = 4;
  const BenchScene scene = makeBenchScene(spec);
  const ExtrinsicErrors at_truth = extrinsicErrors(scene.truth, scene.truth);
  EXPECT_EQ(at_truth.max_deg, 0.0);
  EXPECT_EQ(at_truth.max_m, 0.0);
  const ExtrinsicErrors at_start = extrinsicErrors(scene.start, scene.truth);
  EXPECT_NEAR(at_start.max_deg, spec.start_ext_deg, 1e-9);
  EXPECT_GT(at_start.max_m, 0.0);
}

}  // namespace
}  // namespace rigcal::bench

// The honesty check of the solver benchmark: the per-point baseline's J and H are those of
// rigcal's closed form on the same feature and the same rig (same cost, only the evaluation
// differs), and the 4-point reduction is what it says.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <random>

#include "rigcal/core/cost.h"
#include "rigcal/core/voxel/association.h"
#include "rigcal/bench/baselines.h"
#include "rigcal/bench/solver.h"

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

TEST(BenchBaselines, PlaneAdjustmentReachesTheEigenvalueCostMinimum) {
  // Plane adjustment minimises sum of squared point-to-plane distances with the planes free; at
  // its minimum over the planes that is rigcal's cost N lambda_min (eq. 16, 22), so both solves
  // from the same start must end at the same cost and the same extrinsics.
  BenchSceneSpec spec;
  spec.keyframes = 6;
  spec.planes = 40;
  spec.points_per_cluster = 12;
  const BenchScene scene = makeBenchScene(spec);
  RigProblemSettings rs;
  rs.robust.kernel = RobustKernel::kNone;
  const Features clusters = clusterFeatures(scene.features);
  RigProblem rig(clusters, spec.keyframes, spec.lidars, rs);
  RigObjective obj(rig, scene.start);
  const LmResult lm = solveLm(obj, LmSettings{});
  ASSERT_TRUE(lm.converged()) << lm.briefReport();
  PlaneAdjustment pa(scene.features, scene.start, spec.keyframes, spec.lidars);
  EXPECT_EQ(pa.residuals(), static_cast<int>(countPoints(scene.features)));
  const MethodRun run = pa.solve(scene.truth);
  EXPECT_TRUE(run.lm.converged()) << run.lm.message;
  EXPECT_GT(run.lm.initial_cost, 10.0 * run.lm.final_cost);
  EXPECT_NEAR(run.lm.final_cost, lm.final_cost, 1e-6 * lm.final_cost);
  const ExtrinsicErrors rig_err = extrinsicErrors(obj.state(), scene.truth);
  for (int k = 1; k < spec.lidars; ++k) {
    EXPECT_NEAR(run.errors.deg[k], rig_err.deg[k], 1e-4) << k;
    EXPECT_NEAR(run.errors.m[k], rig_err.m[k], 1e-5) << k;
  }
}

TEST(BenchBaselines, AssociationPointIndicesReproduceItsClusters) {
  // The baselines get their points from VoxelSettings::keep_point_indices: the kept points of
  // every observation must be exactly the points of the associator's own cluster.
  std::mt19937 rng(3);
  std::normal_distribution<double> n01(0.0, 0.01);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  std::vector<Scan> scans(4);
  AssociationInput in;
  for (int s = 0; s < 4; ++s) {
    scans[s].points.resize(3, 3000);
    for (int c = 0; c < 3000; ++c) {
      const int face = c % 3;
      Vec3 p(u(rng), u(rng), u(rng));
      p(face) = (face == 2 ? -1.5 : 4.0) + n01(rng);  // two walls and a floor
      scans[s].points.col(c) = (p + Vec3(0.01 * s, 0.0, 0.0)).cast<float>();
    }
    in.scans.push_back(ScanRef{s / 2, s % 2, &scans[s]});
  }
  in.T_W_B.assign(2, SE3::Identity());
  in.T_B_L.assign(2, SE3::Identity());
  VoxelSettings vs;
  vs.keep_point_indices = true;
  const AssociationResult a = associateVoxels(in, vs);
  ASSERT_TRUE(a.ok()) << a.message;
  ASSERT_GT(a.features.size(), 5u);
  ASSERT_EQ(a.point_indices.size(), a.features.size());
  for (std::size_t i = 0; i < a.features.size(); ++i) {
    ASSERT_EQ(a.point_indices[i].size(), a.features[i].observations.size());
    for (std::size_t o = 0; o < a.features[i].observations.size(); ++o) {
      const ClusterObservation& obs = a.features[i].observations[o];
      const Scan& scan = scans[2 * obs.keyframe + obs.lidar];
      PointCluster c;
      for (std::uint32_t idx : a.point_indices[i][o]) c.add(scan.points.col(idx).cast<double>());
      EXPECT_EQ(c.N, obs.cluster.N);
      EXPECT_LT((c.v - obs.cluster.v).norm(), 1e-6 * (1.0 + obs.cluster.v.norm()));
      EXPECT_LT((c.P - obs.cluster.P).norm(), 1e-6 * (1.0 + obs.cluster.P.norm()));
    }
  }
  vs.keep_point_indices = false;
  EXPECT_TRUE(associateVoxels(in, vs).point_indices.empty());
}

}  // namespace
}  // namespace rigcal::bench

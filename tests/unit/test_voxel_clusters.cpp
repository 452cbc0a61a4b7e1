// The per-feature building blocks of the association: plane / line test, lidar-frame clusters and
// their noise moments.
#include <gtest/gtest.h>

#include <random>

#include "rigcal/core/cluster.h"
#include "rigcal/core/voxel/cluster_builder.h"
#include "rigcal/core/voxel/voxel_cut.h"

using namespace rigcal;

namespace {
Eigen::Matrix3Xd randomPoints(int n, const Vec3& centre, const Vec3& spread, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Matrix3Xd p(3, n);
  for (int i = 0; i < n; ++i) p.col(i) = centre + Vec3(g(rng), g(rng), g(rng)).cwiseProduct(spread);
  return p;
}
}  // namespace

TEST(VoxelNoise, FastAccumulationEqualsGenericSandwich) {
  for (const PointNoiseModel model : {PointNoiseModel{0.02, 0.0}, PointNoiseModel{0.03, 0.002},
                                      PointNoiseModel{0.0, 0.001}}) {
    const Eigen::Matrix3Xd p = randomPoints(200, Vec3(8.0, -3.0, 1.0), Vec3(2.0, 0.5, 3.0), 7);
    ClusterNoise reference;
    NoiseAccumulator fast(model);
    for (Eigen::Index i = 0; i < p.cols(); ++i) {
      reference.add(p.col(i), model.covariance(p.col(i)));
      fast.add(p.col(i));
    }
    const ClusterNoise::Mat9 C = fast.finish().covariance;
    EXPECT_LT((C - reference.covariance).norm(), 1e-12 * reference.covariance.norm());
    EXPECT_LT((C - C.transpose()).norm(), 1e-12 * C.norm());
  }
}

TEST(VoxelNoise, PointAtOriginUsesRangeSigma) {
  const PointNoiseModel model{0.05, 0.01};
  ClusterNoise reference;
  reference.add(Vec3::Zero(), model.covariance(Vec3::Zero()));
  NoiseAccumulator fast(model);
  fast.add(Vec3::Zero());
  EXPECT_LT((fast.finish().covariance - reference.covariance).norm(), 1e-15);
}

TEST(VoxelCluster, BuilderKeepsDigitsOfFarPoints) {
  // A 1 cm thick patch 150 m from the lidar: the shifted accumulation must give the same scatter
  // as fromPoints (which sums about a reference point) and the patch's true thickness.
  const Eigen::Matrix3Xd p = randomPoints(500, Vec3(150.0, 40.0, -5.0), Vec3(0.3, 0.3, 0.01), 3);
  ClusterBuilder builder;
  for (Eigen::Index i = 0; i < p.cols(); ++i) builder.add(p.col(i));
  const PointCluster c = builder.finish();
  const PointCluster ref = PointCluster::fromPoints(p);
  EXPECT_EQ(c.N, 500.0);
  EXPECT_LT((c.v - ref.v).norm(), 1e-10 * ref.v.norm());
  EXPECT_LT((c.scatter() - ref.scatter()).norm(), 1e-9);
  const Eigen::Matrix3Xd q = p.colwise() - p.rowwise().mean();
  const Mat3 direct = q * q.transpose() / 500.0;
  EXPECT_LT((c.scatter() - direct).norm(), 1e-8 * direct.norm());
}

TEST(VoxelClassify, PlaneLineAndBlob) {
  const Mat3 plane = Vec3(0.08, 0.05, 1e-4).asDiagonal();
  const Mat3 blob = Vec3(0.08, 0.07, 0.06).asDiagonal();
  const Mat3 line = Vec3(0.08, 1e-4, 1e-4).asDiagonal();
  const Mat3 R = rotationFromRpy(Vec3(0.3, -0.7, 1.1));
  Vec3 lambda;
  EXPECT_EQ(classifyScatter(R * plane * R.transpose(), 0.04, 0.01, &lambda), VoxelShape::kPlane);
  EXPECT_NEAR(lambda(0), 1e-4, 1e-12);
  EXPECT_NEAR(lambda(2), 0.08, 1e-12);
  EXPECT_EQ(classifyScatter(R * blob * R.transpose(), 0.04, 0.01), VoxelShape::kNeither);
  EXPECT_EQ(classifyScatter(R * line * R.transpose(), 0.04, 0.01), VoxelShape::kLine);
  // The threshold decides: lambda_3 / lambda_2 = 0.05 is a plane for gamma 1/16, not for 1/25.
  const Mat3 thick = Vec3(0.08, 0.05, 0.0025).asDiagonal();
  EXPECT_EQ(classifyScatter(thick, 1.0 / 16.0, 0.01), VoxelShape::kPlane);
  EXPECT_EQ(classifyScatter(thick, 1.0 / 25.0, 0.01), VoxelShape::kNeither);
  EXPECT_EQ(classifyScatter(Mat3::Zero(), 0.04, 0.01), VoxelShape::kLine);
}

TEST(VoxelSettingsTest, ScheduleAndValidation) {
  VoxelSettings s;
  std::string why;
  EXPECT_TRUE(s.isValid(&why)) << why;
  ASSERT_GE(s.schedule.size(), 2u);
  EXPECT_EQ(s.forRound(0).root_voxel_size_m, s.schedule[0].root_voxel_size_m);
  EXPECT_EQ(s.forRound(1).plane_threshold, s.schedule[1].plane_threshold);
  EXPECT_EQ(s.forRound(99).root_voxel_size_m, s.schedule.back().root_voxel_size_m);
  s.schedule.clear();
  EXPECT_EQ(s.forRound(3).root_voxel_size_m, s.root_voxel_size_m);
  s.num_threads = 0;
  EXPECT_FALSE(s.isValid(&why));
  EXPECT_NE(why.find("num_threads"), std::string::npos);
}

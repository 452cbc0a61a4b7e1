// Adaptive voxel association on small synthetic scenes sampled in the test (test_voxel_scene.h).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <numeric>

#include "rigcal/core/voxel/association.h"
#include "test_voxel_scene.h"

using namespace rigcal;
using rigcal::test::boxRoom;
using rigcal::test::Rect;
using rigcal::test::sampleSweep;

namespace {

VoxelSettings unitSettings() {
  VoxelSettings s;
  s.root_voxel_size_m = 1.0;
  s.plane_threshold = 1.0 / 25.0;
  s.noise_models = {PointNoiseModel{0.01, 0.0}, PointNoiseModel{0.02, 0.001}, PointNoiseModel{0.01, 0.0}};
  return s;
}

void expectSameFeatures(const Features& a, const Features& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].observations.size(), b[i].observations.size()) << "feature " << i;
    EXPECT_EQ(a[i].kind, b[i].kind);
    EXPECT_EQ(a[i].label, b[i].label);
    for (std::size_t o = 0; o < a[i].observations.size(); ++o) {
      const ClusterObservation &x = a[i].observations[o], &y = b[i].observations[o];
      EXPECT_EQ(x.keyframe, y.keyframe);
      EXPECT_EQ(x.lidar, y.lidar);
      EXPECT_EQ(x.cluster.N, y.cluster.N);
      EXPECT_TRUE(x.cluster.P == y.cluster.P && x.cluster.v == y.cluster.v) << "feature " << i;
      EXPECT_TRUE(x.noise.covariance == y.noise.covariance) << "feature " << i;
    }
  }
}

// Mean world-frame point-to-plane RMS of the features, from their clusters (Theorems 1-2).
double worldThicknessRms(const Features& features, const AssociationInput& in) {
  double sum = 0.0;
  for (const Feature& f : features) {
    PointCluster world;
    for (const ClusterObservation& o : f.observations)
      world += o.cluster.transformed(in.T_W_B[static_cast<std::size_t>(o.keyframe)] *
                                     in.T_B_L[static_cast<std::size_t>(o.lidar)]);
    sum += Eigen::SelfAdjointEigenSolver<Mat3>(world.scatter()).eigenvalues()(0);
  }
  return std::sqrt(sum / static_cast<double>(features.size()));
}

}  // namespace

TEST(VoxelAssoc, SinglePlaneFromTwoScansIsClusteredWhole) {
  // z = -1.3, not on a root-voxel face (a plane on a face is cut into two half-sheets).
  const std::vector<Rect> floor = {Rect{Vec3(0.2, 0.1, -1.3), Vec3::UnitX(), Vec3::UnitY(), 3.0, 3.0, 7}};
  const auto sweep = sampleSweep(floor, 2, 1, 20000, 0.005, 1);
  const AssociationInput in = sweep.input();
  const AssociationResult r = associateVoxels(in, unitSettings());
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_GT(r.features.size(), 30u);
  std::size_t clustered = 0;
  for (std::size_t i = 0; i < r.features.size(); ++i) {
    const Feature& f = r.features[i];
    EXPECT_EQ(f.label, 7);
    EXPECT_EQ(f.kind, FeatureKind::kPlane);
    ASSERT_EQ(f.observations.size(), 2u);
    EXPECT_EQ(f.observations[0].keyframe, 0);
    EXPECT_EQ(f.observations[1].keyframe, 1);
    for (const ClusterObservation& o : f.observations) {
      EXPECT_GT(o.cluster.N, 0.0);
      // Cluster in the lidar frame: mapped to W its normal is the floor's, and its points lie at z = -1.3.
      const SE3 G = in.T_W_B[static_cast<std::size_t>(o.keyframe)];
      const PointCluster w = o.cluster.transformed(G);
      Eigen::SelfAdjointEigenSolver<Mat3> es(w.scatter());
      EXPECT_GT(std::abs(es.eigenvectors().col(0).z()), 0.999);
      EXPECT_NEAR(w.mean().z(), -1.3, 0.003);
      clustered += static_cast<std::size_t>(o.cluster.N);
    }
  }
  EXPECT_EQ(r.stats.points_used, clustered);
  // The whole floor is one plane: only boundary voxels with under min_points points are left out.
  EXPECT_GT(static_cast<double>(clustered), 0.99 * static_cast<double>(r.stats.num_points));
  EXPECT_LT(worldThicknessRms(r.features, in), 0.006);
}

TEST(VoxelAssoc, BoxRoomIsPureAndCornersAreCut) {
  const auto sweep = sampleSweep(boxRoom(), 3, 2, 20000, 0.01, 2);
  const AssociationResult r = associateVoxels(sweep.input(), unitSettings());
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_GT(associationPurity(r.labels), 0.995);
  const auto per_label = clusteredPointsPerLabel(r.labels);
  for (int label = 0; label < 6; ++label) {
    // 6 scans x 20000 points per plane; recall per plane well above the 80 % target.
    ASSERT_TRUE(per_label.count(label)) << "plane " << label << " never clustered";
    EXPECT_GT(static_cast<double>(per_label.at(label)), 0.85 * 6 * 20000) << "plane " << label;
  }
  // Wall-floor edges make non-planar root voxels that must be split rather than dropped.
  EXPECT_GT(r.stats.num_plane_features, 0);
  EXPECT_EQ(r.stats.num_edge_features, 0);
  std::size_t rejected = 0;
  for (std::size_t n : r.stats.rejected_points) rejected += n;
  EXPECT_EQ(r.stats.points_used + rejected, r.stats.num_points);
}

TEST(VoxelAssoc, StatisticsCountLidarsAndPairs) {
  const auto sweep = sampleSweep(boxRoom(), 2, 3, 5000, 0.01, 3);
  const AssociationResult r = associateVoxels(sweep.input(), unitSettings());
  ASSERT_TRUE(r.ok());
  const AssociationStats& st = r.stats;
  ASSERT_EQ(st.features_per_lidar.size(), 3u);
  std::vector<int> per_lidar(3, 0);
  std::vector<std::vector<int>> pairs(3, std::vector<int>(3, 0));
  std::vector<std::size_t> points(3, 0);
  for (const Feature& f : r.features) {
    std::vector<char> seen(3, 0);
    for (const ClusterObservation& o : f.observations) {
      seen[static_cast<std::size_t>(o.lidar)] = 1;
      points[static_cast<std::size_t>(o.lidar)] += static_cast<std::size_t>(o.cluster.N);
    }
    for (int k = 0; k < 3; ++k)
      for (int l = 0; l < 3; ++l) pairs[k][l] += seen[k] && seen[l];
    for (int k = 0; k < 3; ++k) per_lidar[k] += seen[k];
  }
  EXPECT_EQ(st.features_per_lidar, per_lidar);
  EXPECT_EQ(st.features_per_lidar_pair, pairs);
  EXPECT_EQ(st.points_used_per_lidar, points);
  EXPECT_GT(st.features_per_lidar_pair[1][2], 0);
  EXPECT_EQ(st.num_points, 2u * 3u * 6u * 5000u);
}

TEST(VoxelAssoc, IdenticalClustersForOneTwoAndThreeThreads) {
  const auto sweep = sampleSweep(boxRoom(), 3, 2, 8000, 0.01, 4);
  VoxelSettings s = unitSettings();
  s.num_threads = 1;
  const AssociationResult one = associateVoxels(sweep.input(), s);
  s.num_threads = 2;
  const AssociationResult two = associateVoxels(sweep.input(), s);
  s.num_threads = 3;
  const AssociationResult three = associateVoxels(sweep.input(), s);
  ASSERT_GT(one.features.size(), 50u);
  expectSameFeatures(one.features, two.features);
  expectSameFeatures(one.features, three.features);
  EXPECT_EQ(one.stats.rejected_voxels, two.stats.rejected_voxels);
}

TEST(VoxelAssoc, WithoutNoiseMomentsTheClustersAreTheSameAndTheirNoiseIsZero) {
  const auto sweep = sampleSweep(boxRoom(), 3, 2, 4000, 0.01, 6);
  VoxelSettings s = unitSettings();
  const AssociationResult with = associateVoxels(sweep.input(), s);
  s.noise_moments = false;
  AssociationResult without = associateVoxels(sweep.input(), s);
  ASSERT_GT(with.features.size(), 50u);
  for (const Feature& f : without.features)
    for (const ClusterObservation& o : f.observations) EXPECT_TRUE(o.noise.covariance.isZero(0.0));
  // With the moments copied over, everything else must agree to the bit.
  ASSERT_EQ(with.features.size(), without.features.size());
  for (std::size_t i = 0; i < with.features.size(); ++i) {
    ASSERT_EQ(with.features[i].observations.size(), without.features[i].observations.size());
    for (std::size_t o = 0; o < with.features[i].observations.size(); ++o) {
      EXPECT_FALSE(with.features[i].observations[o].noise.covariance.isZero(0.0));
      without.features[i].observations[o].noise = with.features[i].observations[o].noise;
    }
  }
  expectSameFeatures(with.features, without.features);
  EXPECT_EQ(with.stats.rejected_voxels, without.stats.rejected_voxels);
}

TEST(VoxelAssoc, InputOrderDoesNotMatter) {
  const auto sweep = sampleSweep(boxRoom(), 3, 2, 4000, 0.01, 5);
  AssociationInput in = sweep.input();
  const AssociationResult a = associateVoxels(in, unitSettings());
  std::reverse(in.scans.begin(), in.scans.end());
  const AssociationResult b = associateVoxels(in, unitSettings());
  expectSameFeatures(a.features, b.features);
  for (const Feature& f : a.features)
    for (std::size_t o = 1; o < f.observations.size(); ++o) {
      const auto &p = f.observations[o - 1], &q = f.observations[o];
      EXPECT_TRUE(p.keyframe < q.keyframe || (p.keyframe == q.keyframe && p.lidar < q.lidar));
    }
}

TEST(VoxelAssoc, OneScanMakesNoFeature) {
  const auto sweep = sampleSweep(boxRoom(), 1, 1, 5000, 0.01, 6);
  const AssociationResult r = associateVoxels(sweep.input(), unitSettings());
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r.features.empty());
  EXPECT_GT(r.stats.rejected_voxels[static_cast<int>(VoxelRejection::kTooFewScans)], 0u);
  VoxelSettings s = unitSettings();
  s.min_scans = 1;
  EXPECT_FALSE(associateVoxels(sweep.input(), s).features.empty());
}

TEST(VoxelAssoc, BlurredStateIsRejectedAtStrictThreshold) {
  // Keyframe 1 shifted 15 cm along the floor normal: the floor is two sheets 15 cm apart, so in a
  // 1 m voxel lambda_3 / lambda_2 = (7.5 cm)^2 / (1/12 m^2) = 0.07: refused at gamma = 1/25,
  // accepted at 1/10; in the half-size children the ratio is 4x worse.
  auto sweep = sampleSweep({Rect{Vec3(0, 0, -1.3), Vec3::UnitX(), Vec3::UnitY(), 3.0, 3.0, 0}}, 2, 1, 20000, 0.01, 8);
  AssociationInput in = sweep.input();
  VoxelSettings s = unitSettings();
  const std::size_t good = associateVoxels(in, s).features.size();
  ASSERT_GT(good, 30u);
  in.T_W_B[1].translation().z() += 0.15;
  const AssociationResult blurred = associateVoxels(in, s);
  EXPECT_LT(blurred.features.size(), good / 4);
  // Split down to 0.125 m, the two sheets end up in different leaves: each seen by one scan only.
  EXPECT_GT(blurred.stats.rejected_voxels[static_cast<int>(VoxelRejection::kTooFewScans)], 0u);
  s.plane_threshold = 0.1;
  EXPECT_GT(associateVoxels(in, s).features.size(), good / 2);
}

TEST(VoxelAssoc, EdgeFeaturesOnlyWhenEnabled) {
  // Two thin poles (4 cm star-shaped cross-section) seen by two scans: line-like in the root
  // voxels, neither plane nor line in the deepest ones.
  std::vector<Rect> poles;
  for (int i = 0; i < 4; ++i) {
    const Vec3 w(std::cos(i * M_PI / 4), std::sin(i * M_PI / 4), 0.0);
    poles.push_back(Rect{Vec3(2.3, 0.4, 0.5), Vec3::UnitZ(), w, 1.4, 0.02, 1});
    poles.push_back(Rect{Vec3(-1.6, 2.6, 0.5), Vec3::UnitZ(), w, 1.4, 0.02, 2});
  }
  const auto sweep = sampleSweep(poles, 2, 1, 1000, 0.002, 9);
  VoxelSettings s = unitSettings();
  const AssociationResult off = associateVoxels(sweep.input(), s);
  EXPECT_EQ(off.features.size(), 0u);
  s.max_depth = 1;  // 0.5 m children are still line-like: rejected as lines
  EXPECT_GT(associateVoxels(sweep.input(), s).stats.rejected_voxels[static_cast<int>(VoxelRejection::kLineLike)], 0u);
  s.edge_features = true;
  const AssociationResult on = associateVoxels(sweep.input(), s);
  ASSERT_GT(on.features.size(), 0u);
  std::size_t used = 0;
  for (const Feature& f : on.features) {
    EXPECT_EQ(f.kind, FeatureKind::kEdge);
    EXPECT_TRUE(f.label == 1 || f.label == 2);
    for (const auto& o : f.observations) used += static_cast<std::size_t>(o.cluster.N);
  }
  EXPECT_EQ(on.stats.num_edge_features, static_cast<int>(on.features.size()));
  EXPECT_GT(static_cast<double>(used), 0.9 * static_cast<double>(on.stats.num_points));
}

TEST(VoxelAssoc, GridReuseReinsertsOnlyMovedScans) {
  const auto sweep = sampleSweep(boxRoom(), 3, 2, 5000, 0.01, 10);
  AssociationInput in = sweep.input();
  VoxelSettings s = unitSettings();
  s.schedule.clear();
  VoxelAssociator assoc(s);
  const AssociationResult first = assoc.associate(in);
  EXPECT_TRUE(first.stats.grid_rebuilt);
  EXPECT_EQ(first.stats.scans_reinserted, 6);

  // The same state again: nothing moves, nothing is re-inserted, the result is unchanged.
  const AssociationResult same = assoc.associate(in);
  EXPECT_FALSE(same.stats.grid_rebuilt);
  EXPECT_EQ(same.stats.scans_reinserted, 0);
  expectSameFeatures(first.features, same.features);

  // Keyframe 2 moves 0.3 m: exactly its 2 scans are re-inserted, and the result equals a fresh
  // association at the new state (the other scans did not move at all).
  in.T_W_B[2] = boxplus(in.T_W_B[2], (Vec6() << 0.0, 0.0, 0.02, 0.3, 0.0, 0.0).finished());
  const AssociationResult moved = assoc.associate(in);
  EXPECT_EQ(moved.stats.scans_reinserted, 2);
  expectSameFeatures(moved.features, associateVoxels(in, s).features);

  // Schedule rounds: a move below grid_reuse_tolerance_m keeps the grid; another root size rebuilds.
  VoxelSettings coarse = s;
  coarse.schedule = {AssociationRound{2.0, 0.04}};
  VoxelAssociator assoc2(coarse);
  EXPECT_TRUE(assoc2.associate(in, 0).stats.grid_rebuilt);
  in.T_W_B[1] = boxplus(in.T_W_B[1], (Vec6() << 0.0, 0.0, 0.0, 0.001, 0.0, 0.0).finished());
  const AssociationResult tiny = assoc2.associate(in, 0);
  EXPECT_FALSE(tiny.stats.grid_rebuilt);
  EXPECT_EQ(tiny.stats.scans_reinserted, 0);
  EXPECT_TRUE(assoc2.associate(in).stats.grid_rebuilt);  // settings as given: L = 1 m
}

TEST(VoxelAssoc, InvalidInputIsAStatus) {
  const auto sweep = sampleSweep(boxRoom(), 2, 1, 100, 0.01, 11);
  AssociationInput in = sweep.input();
  in.scans.push_back(in.scans[0]);
  AssociationResult r = associateVoxels(in, unitSettings());
  EXPECT_EQ(r.status, AssociationStatus::kInvalidInput);
  EXPECT_NE(r.message.find("two scans"), std::string::npos) << r.message;
  in = sweep.input();
  in.scans[1].keyframe = 5;
  r = associateVoxels(in, unitSettings());
  EXPECT_EQ(r.status, AssociationStatus::kInvalidInput);
  EXPECT_NE(r.message.find("keyframe 5"), std::string::npos) << r.message;
  VoxelSettings bad = unitSettings();
  bad.min_points = 1;
  EXPECT_FALSE(associateVoxels(sweep.input(), bad).ok());
}

TEST(VoxelAssoc, TrimmingKeepsANeighbouringSliverOut) {
  // A floor and a low 30 cm wall standing on it inside a root voxel: the 1 m voxel passes the
  // plane test with the wall as a sliver; trimming at 3 RMS thicknesses must remove most of it.
  const std::vector<Rect> rects = {Rect{Vec3(0.2, 0.1, -1.3), Vec3::UnitX(), Vec3::UnitY(), 3.0, 3.0, 0},
                                   Rect{Vec3(2.45, 0.1, -1.15), Vec3::UnitY(), Vec3::UnitZ(), 3.0, 0.15, 1}};
  const std::vector<int> counts = {20000, 300};
  auto sweep = sampleSweep({rects[0]}, 2, 1, counts[0], 0.005, 12);
  const auto wall = sampleSweep({rects[1]}, 2, 1, counts[1], 0.005, 13);
  for (std::size_t i = 0; i < sweep.scans.size(); ++i) {  // merge the wall's points into each scan
    Scan& s = sweep.scans[i];
    const Scan& w = wall.scans[i];
    const Eigen::Index n = s.points.cols();
    s.points.conservativeResize(3, n + w.points.cols());
    s.points.rightCols(w.points.cols()) = w.points;
    s.label.insert(s.label.end(), w.label.begin(), w.label.end());
  }
  VoxelSettings s = unitSettings();
  s.outlier_sigma = 0.0;
  const AssociationResult raw = associateVoxels(sweep.input(), s);
  s.outlier_sigma = 3.0;
  const AssociationResult trimmed = associateVoxels(sweep.input(), s);
  const auto wall_in = [](const AssociationResult& r) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < r.features.size(); ++i)
      if (r.features[i].label == 0)
        for (const LabelCount& c : r.labels[i]) n += c.label == 1 ? c.count : 0;
    return n;
  };
  ASSERT_GT(wall_in(raw), 100u);  // the sliver is there without trimming
  EXPECT_LT(wall_in(trimmed), wall_in(raw) / 4);
  EXPECT_GT(trimmed.stats.rejected_voxels[static_cast<int>(VoxelRejection::kOutliers)], 0u);
  EXPECT_GT(associationPurity(trimmed.labels), associationPurity(raw.labels));
  std::size_t rejected = 0;
  for (std::size_t n : trimmed.stats.rejected_points) rejected += n;
  EXPECT_EQ(trimmed.stats.points_used + rejected, trimmed.stats.num_points);
}

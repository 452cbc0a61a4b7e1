// ICP (point-to-point with FS3R, point-to-plane) and the k-d tree wrapper on synthetic clouds.
#include "rigcal/search/nearest_neighbors.h"
#include "rigcal/pipeline/icp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <random>
#include <tuple>

namespace rigcal {
namespace {

/// Points on the faces of a 4 x 3 x 2 m box plus a sphere of radius 0.7 m inside it: a
/// geometry that constrains all six degrees of freedom.
Eigen::Matrix3Xf boxAndSphere(std::mt19937& rng, int count) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Matrix3Xf P(3, count);
  const Eigen::Vector3d half(2.0, 1.5, 1.0);
  for (int i = 0; i < count; ++i) {
    Eigen::Vector3d p;
    if (i % 4 == 0) {
      p = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized() * 0.7 + Eigen::Vector3d(0.5, 0.2, 0.0);
    } else {
      p = Eigen::Vector3d(u(rng), u(rng), u(rng)).cwiseProduct(half);
      const int axis = i % 3;
      p(axis) = (u(rng) > 0 ? 1.0 : -1.0) * half(axis);
    }
    P.col(i) = p.cast<float>();
  }
  return P;
}

TEST(IcpNearestNeighbors, MatchesBruteForce) {
  std::mt19937 rng(1);
  const Eigen::Matrix3Xf pts = boxAndSphere(rng, 2000);
  const NearestNeighbors tree(pts);
  EXPECT_EQ(tree.size(), 2000u);
  std::uniform_real_distribution<double> u(-2.5, 2.5);
  for (int q = 0; q < 50; ++q) {
    const Eigen::Vector3d x(u(rng), u(rng), u(rng));
    std::vector<std::pair<double, int>> all;
    for (int i = 0; i < pts.cols(); ++i) all.push_back({(pts.col(i).cast<double>() - x).squaredNorm(), i});
    std::sort(all.begin(), all.end());
    const std::vector<Neighbor> k = tree.knn(x, 5);
    ASSERT_EQ(k.size(), 5u);
    for (int j = 0; j < 5; ++j) {
      EXPECT_EQ(k[static_cast<std::size_t>(j)].index, all[static_cast<std::size_t>(j)].second);
      EXPECT_NEAR(k[static_cast<std::size_t>(j)].squared_distance, all[static_cast<std::size_t>(j)].first, 1e-5);
    }
    const double r = 0.3;
    std::size_t inside = 0;
    for (const auto& a : all) inside += a.first <= r * r * (1 - 1e-6) ? 1 : 0;
    const std::vector<Neighbor> rad = tree.radius(x, r);
    EXPECT_NEAR(static_cast<double>(rad.size()), static_cast<double>(inside), 1.0);
    for (const Neighbor& nb : rad) EXPECT_LE(nb.squared_distance, r * r * (1 + 1e-5));
    EXPECT_EQ(tree.nearest(x, 1e-9).index, -1);
    // A gated nearest is the unbounded nearest when that lies within the gate, else none; also
    // at a gate of exactly the nearest distance and just below it.
    const Neighbor free = tree.knn(x, 1).front();
    const double d = std::sqrt(free.squared_distance);
    for (const double gate : {0.01, 0.05, 0.2, 1.0, d, std::nextafter(d, 0.0), std::nextafter(d, 1.0)}) {
      const Neighbor gated = tree.nearest(x, gate);
      if (free.squared_distance <= gate * gate) {
        EXPECT_EQ(gated.index, free.index) << gate;
        EXPECT_EQ(gated.squared_distance, free.squared_distance) << gate;
      } else {
        EXPECT_EQ(gated.index, -1) << gate;
      }
    }
  }
  const NearestNeighbors empty{Eigen::Matrix3Xf(3, 0)};
  EXPECT_TRUE(empty.knn(Eigen::Vector3d::Zero(), 3).empty());
  EXPECT_EQ(empty.nearest(Eigen::Vector3d::Zero()).index, -1);
}

// nearest() has a tree of its own (knn and radius keep FLANN's): on many queries near and far
// from a cloud with duplicated and non-finite points, it gives a point at the brute-force smallest
// distance (the brute-force one when no other point lies at that distance), the same float
// distance as knn, and none beyond the gate.
TEST(IcpNearestNeighbors, NearestIsTheClosestPointOnManyQueries) {
  std::mt19937 rng(7);
  Eigen::Matrix3Xf pts = boxAndSphere(rng, 5000);
  for (int i = 0; i < 200; ++i) pts.col(4000 + i) = pts.col(i);  // exact duplicates: ties
  pts.col(17) = Eigen::Vector3f(std::nanf(""), 0.0f, 0.0f);
  const NearestNeighbors tree(pts);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  std::normal_distribution<double> near(0.0, 0.02);
  for (int q = 0; q < 3000; ++q) {
    const int around = (q * 7919) % 4000 == 17 ? 0 : (q * 7919) % 4000;  // a finite point
    const Eigen::Vector3d x = q % 2 == 0 ? Eigen::Vector3d(u(rng), u(rng), u(rng))
                                         : Eigen::Vector3d(pts.col(around).cast<double>() +
                                                           Eigen::Vector3d(near(rng), near(rng), near(rng)));
    const Eigen::Vector3f xf = x.cast<float>();
    float best = std::numeric_limits<float>::max();
    int best_index = -1, at_best = 0;
    for (int i = 0; i < pts.cols(); ++i) {
      if (!pts.col(i).allFinite()) continue;
      const Eigen::Vector3f d = pts.col(i) - xf;
      const float d2 = d.x() * d.x() + d.y() * d.y() + d.z() * d.z();
      if (d2 < best) {
        best = d2;
        best_index = i;
        at_best = 1;
      } else if (d2 == best) {
        ++at_best;
      }
    }
    const Neighbor n = tree.nearest(x);
    ASSERT_GE(n.index, 0);
    EXPECT_EQ(static_cast<float>(n.squared_distance), best) << q;
    if (at_best == 1) {
      EXPECT_EQ(n.index, best_index) << q;
    }
    EXPECT_EQ(n.squared_distance, tree.knn(x, 1).front().squared_distance) << q;
    for (const double gate : {0.01, 0.1, 0.5}) {
      const Neighbor g = tree.nearest(x, gate);
      if (n.squared_distance <= gate * gate) {
        EXPECT_EQ(g.squared_distance, n.squared_distance);
      } else {
        EXPECT_EQ(g.index, -1);
      }
    }
  }
}

// A gated nearest() that cannot reach a point skips the tree search (the empty-space grid). On
// clouds with wide empty space, a flat one (a box of no height), a line, a lone point and one
// whose far outlier makes the grid's cells coarse, a query at every distance, inside the cloud's
// box and beyond it, finds with a gate at (or just above) its nearest distance what the ungated
// query finds, and nothing with a gate just below.
TEST(IcpNearestNeighbors, AGatedQueryFindsWhatTheUngatedOneFindsWhereverItIs) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<Eigen::Matrix3Xf> clouds;
  Eigen::Matrix3Xf two(3, 2000);  // two 1 m blobs 30 m apart
  for (int i = 0; i < two.cols(); ++i)
    two.col(i) = Eigen::Vector3f(u(rng), u(rng), u(rng)) + Eigen::Vector3f(i % 2 == 0 ? 0.0f : 30.0f, 0.0f, 0.0f);
  clouds.push_back(two);
  Eigen::Matrix3Xf flat(3, 1500);  // the floor z = 0 with a 4 m hole
  for (int i = 0; i < flat.cols(); ++i) {
    Eigen::Vector3f p(10.0f * u(rng), 10.0f * u(rng), 0.0f);
    if (p.head<2>().norm() < 4.0f) p.x() += p.x() >= 0.0f ? 4.0f : -4.0f;
    flat.col(i) = p;
  }
  clouds.push_back(flat);
  Eigen::Matrix3Xf line(3, 300);
  for (int i = 0; i < line.cols(); ++i) line.col(i) = Eigen::Vector3f(0.05f * i, 1.0f, -2.0f);
  clouds.push_back(line);
  clouds.push_back(Eigen::Matrix3Xf::Constant(3, 1, 0.5f));
  Eigen::Matrix3Xf outlier = boxAndSphere(rng, 1000);
  outlier.col(0) = Eigen::Vector3f(5000.0f, -3000.0f, 200.0f);
  clouds.push_back(outlier);
  for (std::size_t k = 0; k < clouds.size(); ++k) {
    const NearestNeighbors tree(clouds[k]);
    const Eigen::Vector3f lo = clouds[k].rowwise().minCoeff(), hi = clouds[k].rowwise().maxCoeff();
    std::uniform_real_distribution<double> t(-0.3, 1.3);
    for (int q = 0; q < 2000; ++q) {
      Eigen::Vector3d x;
      for (int r = 0; r < 3; ++r) x(r) = lo(r) + t(rng) * (hi(r) - lo(r) + 2.0) - 1.0;
      const Neighbor free = tree.nearest(x);
      ASSERT_GE(free.index, 0);
      const double d = std::sqrt(free.squared_distance);
      for (const double gate : {d, std::nextafter(d, 1e9), 1.001 * d, 2.0 * d, d + 0.05}) {
        const Neighbor gated = tree.nearest(x, gate);
        if (free.squared_distance <= gate * gate) {
          ASSERT_EQ(gated.index, free.index) << "cloud " << k << " query " << q << " gate " << gate;
          EXPECT_EQ(gated.squared_distance, free.squared_distance);
        }
      }
      for (const double gate : {0.999 * d, 0.5 * d, std::max(0.0, d - 0.05)}) {
        if (gate * gate < free.squared_distance) {
          EXPECT_EQ(tree.nearest(x, gate).index, -1) << k << " " << q;
        }
      }
    }
  }
}

struct IcpCase {
  IcpMethod method;
  IcpRobustKernel kernel;
};

class IcpVariants : public ::testing::TestWithParam<IcpCase> {};

TEST_P(IcpVariants, RecoversAKnownTransformWithNoiseAndOutliers) {
  std::mt19937 rng(2);
  const Eigen::Matrix3Xf target = boxAndSphere(rng, 20000);
  const SE3 T_true = makeSE3(rotationFromRpy(Vec3(0.05, -0.08, 0.12)), Vec3(0.12, -0.08, 0.05));
  // Source: 8000 of the target points seen from the source frame, 3 mm noise, 10% outliers.
  Eigen::Matrix3Xf src(3, 8000);
  std::normal_distribution<double> n(0.0, 0.003);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int i = 0; i < src.cols(); ++i) {
    Eigen::Vector3d p = T_true.inverse() * target.col(2 * i + 1).cast<double>();
    p += Eigen::Vector3d(n(rng), n(rng), n(rng));
    if (i % 10 == 0) p = Eigen::Vector3d(u(rng), u(rng), u(rng));
    src.col(i) = p.cast<float>();
  }
  IcpSettings s;
  s.method = GetParam().method;
  s.kernel = GetParam().kernel;
  s.max_correspondence_distance_m = 0.5;
  s.huber_delta_m = 0.01;
  s.trimmed_fraction = 0.85;
  s.gate_rmse_factor = 5.0;
  s.min_correspondence_distance_m = 0.05;
  const IcpResult r = icp(src, target, SE3::Identity(), s);
  EXPECT_TRUE(r.converged) << toString(r.status) << " " << r.message;
  // Point-to-point sees exact correspondences up to the 3 mm noise; point-to-plane is limited by
  // the PCA normals of a target with ~5 cm spacing (the sphere's curvature tilts them).
  const double tol_deg = s.method == IcpMethod::kPointToPlane ? 0.03 : 0.01;
  EXPECT_LT(rotationDistance(r.T_target_source, T_true), tol_deg * M_PI / 180.0)
      << rotationDistance(r.T_target_source, T_true) * 180 / M_PI << " deg";
  EXPECT_LT(translationDistance(r.T_target_source, T_true), 1e-3);
  EXPECT_GT(r.inliers, 4800u);
  EXPECT_LT(r.rmse_m, 0.01);
}

INSTANTIATE_TEST_SUITE_P(
    Icp, IcpVariants,
    ::testing::Values(IcpCase{IcpMethod::kPointToPointFs3r, IcpRobustKernel::kHuber},
                      IcpCase{IcpMethod::kPointToPointFs3r, IcpRobustKernel::kTrimmed},
                      IcpCase{IcpMethod::kPointToPlane, IcpRobustKernel::kHuber},
                      IcpCase{IcpMethod::kPointToPlane, IcpRobustKernel::kTrimmed}));

TEST(Icp, PointToPlaneHandlesIndependentlyResampledSurfaces) {
  std::mt19937 rng(5);
  const Eigen::Matrix3Xf target = boxAndSphere(rng, 20000);
  const SE3 T_true = makeSE3(rotationFromRpy(Vec3(0.05, -0.08, 0.12)), Vec3(0.12, -0.08, 0.05));
  const Eigen::Matrix3Xf src = (T_true.inverse().cast<float>() * boxAndSphere(rng, 8000)).eval();
  IcpSettings s;
  s.method = IcpMethod::kPointToPlane;
  s.max_correspondence_distance_m = 0.5;
  s.huber_delta_m = 0.02;
  const IcpResult r = icp(src, target, SE3::Identity(), s);
  EXPECT_TRUE(r.converged) << r.message;
  EXPECT_LT(rotationDistance(r.T_target_source, T_true), 0.05 * M_PI / 180.0);
  EXPECT_LT(translationDistance(r.T_target_source, T_true), 2e-3);
}

TEST(Icp, ExactCopyConvergesToTheTruthFromIdentity) {
  std::mt19937 rng(3);
  const Eigen::Matrix3Xf target = boxAndSphere(rng, 5000);
  const SE3 T_true = makeSE3(rotationFromRpy(Vec3(0.02, 0.03, -0.04)), Vec3(0.05, 0.02, -0.03));
  const Eigen::Matrix3Xf src = (T_true.inverse().cast<float>() * target).eval();
  for (IcpMethod m : {IcpMethod::kPointToPointFs3r, IcpMethod::kPointToPlane}) {
    IcpSettings s;
    s.method = m;
    const IcpResult r = icp(src, target, SE3::Identity(), s);
    EXPECT_TRUE(r.converged);
    EXPECT_LT(rotationDistance(r.T_target_source, T_true), 1e-6);
    EXPECT_LT(translationDistance(r.T_target_source, T_true), 1e-6);
  }
}

TEST(Icp, ReportsTooFewCorrespondencesAndInvalidInput) {
  std::mt19937 rng(4);
  const Eigen::Matrix3Xf target = boxAndSphere(rng, 1000);
  const SE3 far = makeSE3(Mat3::Identity(), Vec3(100.0, 0.0, 0.0));
  IcpSettings s;
  EXPECT_EQ(icp(target, target, far, s).status, IcpStatus::kTooFewCorrespondences);
  EXPECT_EQ(icp(Eigen::Matrix3Xf(3, 0), target, SE3::Identity(), s).status, IcpStatus::kInvalidInput);
  const IcpTarget no_normals(target, false);
  s.method = IcpMethod::kPointToPlane;
  EXPECT_EQ(icp(target, no_normals, SE3::Identity(), s).status, IcpStatus::kInvalidInput);
}

TEST(Icp, VoxelDownsampleKeepsOnePointPerVoxel) {
  Eigen::Matrix3Xf p(3, 4);
  p << 0.01f, 0.02f, 0.5f, 0.51f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f;
  const Eigen::Matrix3Xf d = voxelDownsample(p, 0.1);
  ASSERT_EQ(d.cols(), 2);
  EXPECT_NEAR(d(0, 0), 0.015f, 1e-6f);
  EXPECT_NEAR(d(0, 1), 0.505f, 1e-6f);
}

// voxelDownsample against a reference written here: a std::map from cell to the running sum in
// input order, cells in key order. The same points (bit for bit) in the same order.
void expectTheReferenceCentroids(const Eigen::Matrix3Xf& p, double voxel) {
  std::map<std::tuple<long, long, long>, std::pair<Eigen::Vector3d, int>> cells;
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    if (!p.col(i).allFinite()) continue;
    const Eigen::Vector3d q = p.col(i).cast<double>();
    auto& c = cells[{static_cast<long>(std::floor(q.x() / voxel)), static_cast<long>(std::floor(q.y() / voxel)),
                     static_cast<long>(std::floor(q.z() / voxel))}];
    if (c.second == 0) c.first.setZero();
    c.first += q;
    ++c.second;
  }
  const Eigen::Matrix3Xf d = voxelDownsample(p, voxel);
  ASSERT_EQ(d.cols(), static_cast<Eigen::Index>(cells.size()));
  Eigen::Index k = 0;
  for (const auto& [key, c] : cells) {
    const Eigen::Vector3f want = (c.first / c.second).cast<float>();
    EXPECT_TRUE(d.col(k) == want) << "cell " << k;
    ++k;
  }
}

// Points on both sides of zero (floor, not truncation), duplicates and a non-finite point; and a
// cloud whose cells span more than the 64 bits the packed sort has (its fallback).
TEST(Icp, VoxelDownsampleIsEachCellsCentroidInCellOrder) {
  Eigen::Matrix3Xf p(3, 4000);
  std::uint64_t state = 7;
  for (Eigen::Index i = 0; i < p.cols(); ++i)
    for (int r = 0; r < 3; ++r) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      p(r, i) = static_cast<float>(static_cast<double>(state >> 40) / 16777216.0 * 2.0 - 1.0);
    }
  p.col(10) = p.col(11);
  p(1, 20) = std::numeric_limits<float>::quiet_NaN();
  expectTheReferenceCentroids(p, 0.25);
  Eigen::Matrix3Xf wide = p;
  wide.col(30) << 1e11f, -1e11f, 1e11f;  // 1e18 cells of 1e-7 m from the rest on each axis
  expectTheReferenceCentroids(wide, 1e-7);
}

}  // namespace
}  // namespace rigcal

// The measured covariance terms (core/covariance_terms.h): the jackknife and spread estimators on
// samples of known covariance, the range-error transform of a cluster against the transformed
// points, and the keyframe removal.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "rigcal/core/covariance_terms.h"
#include "rigcal/pipeline/uncertainty.h"

using namespace rigcal;

namespace {
Eigen::Matrix3Xd planePatch(std::mt19937& rng, const Vec3& centre, int n) {
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  std::normal_distribution<double> nd(0.0, 0.003);
  Eigen::Matrix3Xd p(3, n);
  for (int i = 0; i < n; ++i) p.col(i) = centre + Vec3(nd(rng), u(rng), u(rng));
  return p;
}

Eigen::Matrix3Xd withRange(const Eigen::Matrix3Xd& p, double offset, double scale) {
  Eigen::Matrix3Xd q = p;
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    const double r = p.col(i).norm();
    q.col(i) = p.col(i) / r * ((1.0 + scale) * r + offset);
  }
  return q;
}
}  // namespace

TEST(CovarianceTerms, JackknifeOfGroupMeansRecoversTheVarianceOfTheMean) {
  // x = mean of G groups of n draws of N(0, s^2): Var(x) = s^2 / (G n). The delete-a-group
  // jackknife of x from the G leave-one-group-out means estimates it without knowing s.
  std::mt19937 rng(3);
  std::normal_distribution<double> nd(0.0, 2.0);
  const int G = 8, n = 50, trials = 400;
  double sum = 0.0;
  for (int t = 0; t < trials; ++t) {
    std::vector<double> group(G, 0.0);
    for (int g = 0; g < G; ++g)
      for (int i = 0; i < n; ++i) group[g] += nd(rng) / n;
    double total = 0.0;
    for (double m : group) total += m;
    std::vector<Eigen::VectorXd> loo;
    for (int g = 0; g < G; ++g) loo.push_back(Eigen::VectorXd::Constant(1, (total - group[g]) / (G - 1)));
    sum += jackknifeCovariance(loo)(0, 0);
  }
  const double expected = 4.0 / (G * n);
  EXPECT_NEAR(sum / trials, expected, 0.12 * expected);
}

TEST(CovarianceTerms, SpreadAndConsiderAreSumsOfOuterProducts) {
  const Eigen::VectorXd a = (Eigen::VectorXd(2) << 1.0, 2.0).finished();
  const Eigen::VectorXd b = (Eigen::VectorXd(2) << -3.0, 0.5).finished();
  const Eigen::MatrixXd expected_sum = a * a.transpose() + b * b.transpose();
  EXPECT_LT((considerCovariance({a, b}) - expected_sum).norm(), 1e-12);
  EXPECT_LT((spreadCovariance({a, b}) - 0.5 * expected_sum).norm(), 1e-12);
  EXPECT_EQ(jackknifeCovariance({}).size(), 0);
}

TEST(CovarianceTerms, RangeScaleOfAClusterIsExactAndTheOffsetFirstOrder) {
  std::mt19937 rng(5);
  const Eigen::Matrix3Xd p = planePatch(rng, Vec3(8.0, 1.0, -0.5), 200);
  const PointCluster c = PointCluster::fromPoints(p);
  IntrinsicError scale;
  scale.range_scale = 1e-3;
  const PointCluster scaled = intrinsicErrorCluster(c, scale);
  const PointCluster scaled_points = PointCluster::fromPoints(withRange(p, 0.0, 1e-3));
  EXPECT_LT((scaled.P - scaled_points.P).norm(), 1e-9 * scaled_points.P.norm());
  EXPECT_LT((scaled.v - scaled_points.v).norm(), 1e-9 * scaled_points.v.norm());
  // The offset: the centroid moves as the points' mean does, the plane normal's offset too.
  IntrinsicError offset;
  offset.range_offset_m = 0.01;
  const PointCluster shifted = intrinsicErrorCluster(c, offset);
  const PointCluster shifted_points = PointCluster::fromPoints(withRange(p, 0.01, 0.0));
  const Vec3 m = shifted.v / shifted.N, m_points = shifted_points.v / shifted_points.N;
  EXPECT_LT((m - m_points).norm(), 2e-4);  // 2 % of the 10 mm offset
  EXPECT_GT((m - c.v / c.N).norm(), 0.009);
}

TEST(CovarianceTerms, AzimuthIsATurnAboutZAndElevationLowersTheCentroid) {
  std::mt19937 rng(7);
  const Eigen::Matrix3Xd p = planePatch(rng, Vec3(6.0, 2.0, 1.0), 100);
  const PointCluster c = PointCluster::fromPoints(p);
  IntrinsicError az;
  az.azimuth_rad = 1e-3;
  const Mat3 Rz = expSO3(Vec3(0.0, 0.0, 1e-3));
  const PointCluster turned = intrinsicErrorCluster(c, az);
  const PointCluster turned_points = PointCluster::fromPoints(Rz * p);
  EXPECT_LT((turned.P - turned_points.P).norm(), 1e-9 * c.P.norm());
  IntrinsicError el;
  el.elevation_rad = 1e-3;
  const PointCluster lowered = intrinsicErrorCluster(c, el);
  const Vec3 m0 = c.v / c.N, m1 = lowered.v / lowered.N;
  const double el0 = std::atan2(m0.z(), m0.head<2>().norm()), el1 = std::atan2(m1.z(), m1.head<2>().norm());
  EXPECT_NEAR(el0 - el1, 1e-3, 1e-9);
  EXPECT_NEAR(m1.norm(), m0.norm(), 1e-9);
}

TEST(CovarianceTerms, WithoutKeyframesDropsTheirObservationsAndFeaturesLeftAlone) {
  Features features(2);
  for (int j = 0; j < 3; ++j) {
    ClusterObservation o;
    o.keyframe = j;
    features[0].observations.push_back(o);
    if (j < 2) features[1].observations.push_back(o);
  }
  const Features kept = withoutKeyframes(features, {0, 1, 0});
  ASSERT_EQ(kept.size(), 1u);  // feature 1 has only keyframe 0 left
  ASSERT_EQ(kept[0].observations.size(), 2u);
  EXPECT_EQ(kept[0].observations[0].keyframe, 0);
  EXPECT_EQ(kept[0].observations[1].keyframe, 2);
}

TEST(CovarianceTerms, SettingsAreValidated) {
  UncertaintySettings u;
  EXPECT_TRUE(u.isValid());
  u.jackknife_blocks = 1;
  std::string why;
  EXPECT_FALSE(u.isValid(&why));
  EXPECT_NE(why.find("jackknife_blocks"), std::string::npos);
  u = UncertaintySettings();
  u.grid_shifts = {1.0};
  EXPECT_FALSE(u.isValid());
}

TEST(CovarianceTerms, DominantTermComparesInUnitsOfTheLimits) {
  const double rot_lim = 0.1 * M_PI / 180.0, trans_lim = 0.01;
  const Mat6 small = Mat6::Identity() * 1e-12;
  Mat6 rot = small, trans = small;
  rot(2, 2) = std::pow(0.5 * rot_lim, 2);    // half the rotation limit
  trans(4, 4) = std::pow(0.6 * trans_lim, 2);  // 0.6 of the translation limit: larger in limit units
  EXPECT_EQ(dominantTerm(rot, trans, small, small, rot_lim, trans_lim), "association");
  EXPECT_EQ(dominantTerm(small, rot, trans, small, rot_lim, trans_lim), "scan-to-scan variation");
  EXPECT_EQ(dominantTerm(trans, small, rot, small, rot_lim, trans_lim), "point noise");
  EXPECT_EQ(dominantTerm(small, small, rot, trans, rot_lim, trans_lim), "sensor intrinsics");
}

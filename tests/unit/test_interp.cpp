// SE(n) -> SO(n+1) map (eq. 48-51) and covariance-preserving SE(3) interpolation (eq. 52-54).
#include "rigcal/core/registration/interpolation.h"
#include "rigcal/core/registration/se_n_map.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <random>

namespace rigcal::registration {
namespace {

Vec6 randomVec6(std::mt19937& rng, double sr, double st) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vec6 v;
  for (int i = 0; i < 6; ++i) v(i) = n(rng) * (i < 3 ? sr : st);
  return v;
}

SE3 randomPose(std::mt19937& rng) { return expSE3(randomVec6(rng, 1.0, 3.0)); }

Mat6 randomCov(std::mt19937& rng, double sr, double st) {
  std::normal_distribution<double> n(0.0, 1.0);
  Mat6 A;
  for (int i = 0; i < 36; ++i) A(i) = n(rng);
  Mat6 S = Mat6::Zero();
  S.diagonal() << sr, sr, sr, st, st, st;
  return S * (A * A.transpose() / 6.0 + 0.2 * Mat6::Identity()) * S;
}

TEST(Interp, SeToSoMapIsInvertibleAndOrthogonal) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 50; ++trial) {
    const SE3 T = randomPose(rng);
    for (double eps : {1e-3, 0.05, 0.3}) {
      const Eigen::MatrixXd X = seToSo(T.linear(), T.translation(), eps);
      EXPECT_LT((X.transpose() * X - Eigen::Matrix4d::Identity()).norm(), 1e-12);
      EXPECT_NEAR(X.determinant(), 1.0, 1e-12);
      // Close to F(T) of eq. 48 to O(eps^2 |t|^2).
      const Eigen::MatrixXd F = seToSoMatrix(T.linear(), T.translation(), eps);
      EXPECT_LT((X - F).norm(), eps * eps * (1.0 + T.translation().squaredNorm()));
      const SePose back = soToSe(X, eps);
      EXPECT_LT((back.R - T.linear()).norm(), 1e-11);
      EXPECT_LT((back.t - T.translation()).norm(), 1e-10 * (1.0 + T.translation().norm()));
    }
  }
}

TEST(Interp, OrthonormaliseEqualsTheSvdProjection) {
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k : {3, 4, 6}) {
    Eigen::MatrixXd A(k, k);
    for (int i = 0; i < k * k; ++i) A(i) = n(rng);
    const Orthonormalised o = orthonormalise(A);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::VectorXd s = Eigen::VectorXd::Ones(k);
    if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) s(k - 1) = -1;
    const Eigen::MatrixXd ref = svd.matrixU() * s.asDiagonal() * svd.matrixV().transpose();
    EXPECT_LT((o.X - ref).norm(), 1e-9) << k;
  }
}

class InterpMethods : public ::testing::TestWithParam<InterpolationMethod> {};

TEST_P(InterpMethods, EndStampsReturnTheEndPosesAndCovariances) {
  std::mt19937 rng(3);
  InterpolationSettings s;
  s.method = GetParam();
  for (int trial = 0; trial < 10; ++trial) {
    StampedPoseWithCovariance a{randomPose(rng), randomCov(rng, 1e-3, 1e-2), 10.0};
    StampedPoseWithCovariance b{a.T * expSE3(randomVec6(rng, 0.3, 0.5)), randomCov(rng, 2e-3, 3e-2), 10.1};
    const InterpolatedPose at_a = interpolatePose(a, b, a.stamp_s, s);
    const InterpolatedPose at_b = interpolatePose(a, b, b.stamp_s, s);
    ASSERT_EQ(at_a.status, Status::kOk);
    EXPECT_LT(rotationDistance(at_a.T, a.T), 1e-10);
    EXPECT_LT(translationDistance(at_a.T, a.T), 1e-9);
    EXPECT_LT(rotationDistance(at_b.T, b.T), 1e-10);
    EXPECT_LT(translationDistance(at_b.T, b.T), 1e-9);
    EXPECT_LT((at_a.cov - a.cov).norm(), 1e-6 * a.cov.norm());
    EXPECT_LT((at_b.cov - b.cov).norm(), 1e-6 * b.cov.norm());
  }
}

TEST_P(InterpMethods, CovarianceAgreesWithMonteCarlo) {
  std::mt19937 rng(4);
  InterpolationSettings s;
  s.method = GetParam();
  const StampedPoseWithCovariance a{randomPose(rng), randomCov(rng, 2e-3, 2e-2), 0.0};
  const StampedPoseWithCovariance b{a.T * expSE3(randomVec6(rng, 0.4, 1.0)), randomCov(rng, 3e-3, 1e-2), 0.1};
  const int runs = 4000;
  for (double stamp : {0.025, 0.05, 0.08}) {
    const InterpolatedPose nominal = interpolatePose(a, b, stamp, s);
    const Eigen::LLT<Mat6> la(a.cov), lb(b.cov);
    std::normal_distribution<double> n(0.0, 1.0);
    Mat6 emp = Mat6::Zero();
    for (int run = 0; run < runs; ++run) {
      Vec6 za, zb;
      for (int i = 0; i < 6; ++i) { za(i) = n(rng); zb(i) = n(rng); }
      const SE3 Ta = boxplus(a.T, la.matrixL() * za), Tb = boxplus(b.T, lb.matrixL() * zb);
      const Vec6 e = boxminus(interpolatePoseOnly(Ta, Tb, nominal.fraction, s), nominal.T);
      emp += e * e.transpose();
    }
    emp /= runs;
    const double rel = (emp - nominal.cov).norm() / nominal.cov.norm();
    EXPECT_LT(rel, 0.15) << "stamp " << stamp;
    std::printf("stamp %.3f: relative Frobenius error %.3f\n", stamp, rel);
  }
}

INSTANTIATE_TEST_SUITE_P(Interp, InterpMethods,
                         ::testing::Values(InterpolationMethod::kGeodesic, InterpolationMethod::kSo4Chordal));

TEST(Interp, GeodesicReturnsTheTruePoseOnAConstantVelocityScrew) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    const SE3 T0 = randomPose(rng);
    const Vec6 xi = randomVec6(rng, 0.8, 2.0);  // twist per second
    const StampedPoseWithCovariance a{T0, Mat6::Identity() * 1e-4, 1.0};
    const StampedPoseWithCovariance b{T0 * expSE3(xi * 0.5), Mat6::Identity() * 1e-4, 1.5};
    for (double stamp : {1.0, 1.1, 1.25, 1.37, 1.5}) {
      const SE3 truth = T0 * expSE3(xi * (stamp - 1.0));
      const InterpolatedPose got = interpolatePose(a, b, stamp);
      EXPECT_LT(rotationDistance(got.T, truth), 1e-12);
      EXPECT_LT(translationDistance(got.T, truth), 1e-11);
    }
  }
}

TEST(Interp, So4ChordalDeviationFromTheScrewIsSmallAndVanishesAtTheMidpointRotation) {
  std::mt19937 rng(6);
  InterpolationSettings s;
  s.method = InterpolationMethod::kSo4Chordal;
  double worst_rot = 0.0, worst_t = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    const SE3 T0 = randomPose(rng);
    const Vec6 xi = randomVec6(rng, 0.1, 0.5);  // ~10 deg, ~0.5 m between the ends
    const SE3 T1 = T0 * expSE3(xi);
    for (double f : {0.25, 0.5, 0.75}) {
      const SE3 truth = T0 * expSE3(xi * f);
      const SE3 got = interpolatePoseOnly(T0, T1, f, s);
      worst_rot = std::max(worst_rot, rotationDistance(got, truth));
      worst_t = std::max(worst_t, translationDistance(got, truth));
      if (f == 0.5) {
        EXPECT_LT(logSO3(got.linear().transpose() * truth.linear()).norm(), 1e-3);
      }
    }
  }
  EXPECT_LT(worst_rot, 1e-3);
  EXPECT_LT(worst_t, 0.05);
  std::printf("SO(4) chordal vs screw: worst rotation %.2e rad, translation %.2e m\n", worst_rot, worst_t);
}

TEST(Interp, InvalidStampsAreReported) {
  const StampedPoseWithCovariance a{SE3::Identity(), Mat6::Identity(), 1.0};
  const StampedPoseWithCovariance b{SE3::Identity(), Mat6::Identity(), 2.0};
  EXPECT_EQ(interpolatePose(a, b, 2.5).status, Status::kInvalidInput);
  EXPECT_EQ(interpolatePose(b, a, 1.5).status, Status::kInvalidInput);
  InterpolationSettings s;
  s.allow_extrapolation = true;
  EXPECT_EQ(interpolatePose(a, b, 2.5, s).status, Status::kOk);
}

}  // namespace
}  // namespace rigcal::registration

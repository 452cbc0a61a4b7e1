// Covariance and observability of the extrinsics: degenerate captures are named, not hidden.
#include <gtest/gtest.h>

#include "rigcal/core/covariance.h"
#include "rigcal/core/rig.h"
#include "support/synthetic_rig.h"
#include "support/covariance_forms.h"

using namespace rigcal;

namespace {

// Covariances at the optimum (where they are used), solved from the truth.
std::vector<Mat6> extrinsicCovariances(const test::SyntheticRig& rig, int M, int K) {
  RigProblem problem(rig.features, M, K, {});
  RigObjective objective(problem, rig.truth);
  solveLm(objective, {});
  const Eigen::MatrixXd I = test::laplaceInformation(problem, objective.state());
  std::vector<Mat6> out;
  const Eigen::MatrixXd cov = covarianceFromInformation(I);
  for (int k = 1; k < K; ++k) out.push_back(marginalBlock(cov, problem.extrinsicIndex(k)));
  return out;
}

}  // namespace

TEST(RigObservability, WellConditionedSweepIsOk) {
  test::SyntheticRigSpec spec;
  const test::SyntheticRig rig = test::makeSyntheticRig(spec);
  for (const Mat6& cov : extrinsicCovariances(rig, spec.keyframes, spec.lidars)) {
    const Observability o = analyseObservability(cov, {});
    EXPECT_TRUE(o.ok) << o.description;
    EXPECT_LT(std::sqrt(cov(3, 3)), 0.005);
  }
}

TEST(RigDegeneracy, FieldYawSweepLosesXYTranslationAndYaw) {
  test::SyntheticRigSpec spec;
  spec.scene = test::SyntheticScene::kField;
  spec.wobble_deg = 0.0;
  spec.planes = 80;
  const test::SyntheticRig rig = test::makeSyntheticRig(spec);
  for (const Mat6& cov : extrinsicCovariances(rig, spec.keyframes, spec.lidars)) {
    const Observability o = analyseObservability(cov, {});
    EXPECT_FALSE(o.ok);
    // x/y translation and yaw unconstrained (10x beyond the limits); z, roll and pitch are
    // constrained by the ground.
    const CovarianceSettings lim;
    EXPECT_GT(std::sqrt(cov(3, 3)), 10 * lim.max_stddev_translation_m);
    EXPECT_GT(std::sqrt(cov(4, 4)), 10 * lim.max_stddev_translation_m);
    EXPECT_GT(std::sqrt(cov(2, 2)) * 180 / M_PI, 10 * lim.max_stddev_rotation_deg);
    EXPECT_LT(std::sqrt(cov(5, 5)), lim.max_stddev_translation_m);
    EXPECT_LT(std::sqrt(cov(0, 0)) * 180 / M_PI, lim.max_stddev_rotation_deg);
    EXPECT_EQ(o.weak_axes, (std::vector<std::string>{"yaw", "translation x", "translation y"}))
        << o.description;
  }
}

TEST(RigDegeneracy, StaticCorridorLosesTranslationAlongCorridor) {
  test::SyntheticRigSpec spec;
  spec.scene = test::SyntheticScene::kCorridor;
  spec.keyframes = 1;
  spec.planes = 120;
  spec.observe_probability = 0.9;
  const test::SyntheticRig rig = test::makeSyntheticRig(spec);
  for (const Mat6& cov : extrinsicCovariances(rig, 1, spec.lidars)) {
    const Observability o = analyseObservability(cov, {});
    EXPECT_FALSE(o.ok);
    EXPECT_FALSE(o.weakest_is_rotation);
    EXPECT_GT(std::abs(o.weakest_direction(3)), 0.99);  // translation along x, the corridor
    EXPECT_NE(o.description.find("translation along x"), std::string::npos) << o.description;
    EXPECT_EQ(o.weak_axes, (std::vector<std::string>{"translation x"})) << o.description;
  }
}

TEST(RigCovariance, RelativeExtrinsicCovarianceMatchesSampling) {
  // First-order propagation of the joint covariance to T_a_b checked by sampling.
  std::mt19937 rng(3);
  const SE3 T_B_a = makeSE3(expSO3(Vec3(0.3, -0.2, 1.0)), Vec3(1.0, 0.5, -0.2));
  const SE3 T_B_b = makeSE3(expSO3(Vec3(-0.1, 0.4, -2.0)), Vec3(-0.7, 0.9, 0.1));
  Eigen::Matrix<double, 12, 12> A = Eigen::Matrix<double, 12, 12>::Random();
  const Eigen::Matrix<double, 12, 12> joint = 1e-6 * (A * A.transpose() + Eigen::Matrix<double, 12, 12>::Identity());
  const Mat6 predicted = relativeCovariance(T_B_a, joint);
  const Eigen::LLT<Eigen::Matrix<double, 12, 12>> llt(joint);
  std::normal_distribution<double> n01(0.0, 1.0);
  Mat6 empirical = Mat6::Zero();
  const int runs = 20000;
  const SE3 T_ab = T_B_a.inverse() * T_B_b;
  for (int r = 0; r < runs; ++r) {
    Eigen::Matrix<double, 12, 1> z;
    for (int i = 0; i < 12; ++i) z(i) = n01(rng);
    const Eigen::Matrix<double, 12, 1> e = llt.matrixL() * z;
    const SE3 Ta = boxplus(T_B_a, e.head<6>()), Tb = boxplus(T_B_b, e.tail<6>());
    const Vec6 d = boxminus(Ta.inverse() * Tb, T_ab);
    empirical += d * d.transpose() / runs;
  }
  EXPECT_LT((empirical - predicted).norm(), 0.05 * predicted.norm());
}

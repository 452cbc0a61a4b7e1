// The reported extrinsic covariance (covariance.h ExtrinsicCovariance): poses marginalised exactly
// before the unobservability floor, the empirical sandwich from the features' own gradients, and
// their covering. Also the base-pinned keyframes of stage 1 (stages.h).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <random>

#include "rigcal/core/covariance.h"
#include "rigcal/core/rig.h"
#include "rigcal/core/stages.h"
#include "support/synthetic_rig.h"

using namespace rigcal;

namespace {

Eigen::MatrixXd randomSpd(std::mt19937& rng, int n, double scale) {
  std::normal_distribution<double> nd(0.0, 1.0);
  Eigen::MatrixXd A(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) A(i, j) = nd(rng);
  return scale * (A * A.transpose() + n * Eigen::MatrixXd::Identity(n, n));
}

double minEigen(const Eigen::MatrixXd& A) {
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (A + A.transpose())).eigenvalues()(0);
}

}  // namespace

TEST(MarginalCovariance, EqualsTheBlockOfTheInverse) {
  std::mt19937 rng(1);
  // 4 pose blocks then 2 extrinsic blocks, information of ~(1 mm, 0.01 deg)^-2: nothing floored.
  const Eigen::MatrixXd H = randomSpd(rng, 36, 1e6);
  const Eigen::MatrixXd exact = H.inverse().bottomRightCorner(12, 12);
  const Eigen::MatrixXd m = marginalCovarianceFromInformation(H, 24);
  EXPECT_LT((m - exact).norm(), 1e-9 * exact.norm());
}

// A narrow base lidar leaves a pose direction weak: here a joint direction at 5e-6 of the top
// eigenvalue (below the 1e-5 floor), yet known to ~1e-2 of the limits in absolute terms, with 1 %
// of it in the extrinsic. The floor on the joint information declared it unobservable and leaked variance
// into the extrinsic marginal; marginalising the poses first gives the exact marginal.
TEST(MarginalCovariance, WeakPoseDirectionDoesNotReadAsUnobservableExtrinsic) {
  std::mt19937 rng(2);
  std::normal_distribution<double> nd(0.0, 1.0);
  Eigen::MatrixXd Jac(100, 12);
  for (int i = 0; i < Jac.rows(); ++i)
    for (int j = 0; j < Jac.cols(); ++j) Jac(i, j) = nd(rng);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Jac.leftCols(6), Eigen::ComputeThinU | Eigen::ComputeThinV);
  Eigen::VectorXd sv = svd.singularValues();
  sv(5) = std::sqrt(5e-6) * sv(0);
  Jac.leftCols(6) = svd.matrixU() * sv.asDiagonal() * svd.matrixV().transpose();
  // Couple it: moving the pose along v looks like moving the extrinsic by 1 % along its first axis,
  // so the joint's weak direction is [v; -0.01 e_0].
  Jac.leftCols(6) += 0.01 * Jac.col(6) * svd.matrixV().col(5).transpose();
  // Information in limit-scaled units with a top eigenvalue of 1e9, back to physical units.
  const CovarianceSettings cs;
  Eigen::VectorXd lim(12);
  for (int b = 0; b < 2; ++b)
    lim.segment<6>(6 * b) << Eigen::Vector3d::Constant(cs.max_stddev_rotation_deg * M_PI / 180.0),
        Eigen::Vector3d::Constant(cs.max_stddev_translation_m);
  Eigen::MatrixXd Hs = Jac.transpose() * Jac;
  Hs *= 1e9 / Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Hs).eigenvalues().maxCoeff();
  const Eigen::MatrixXd H = lim.cwiseInverse().asDiagonal() * Hs * lim.cwiseInverse().asDiagonal();
  const Eigen::MatrixXd exact = H.inverse().bottomRightCorner(6, 6);
  const Eigen::MatrixXd schur = marginalCovarianceFromInformation(H, 6, cs);
  EXPECT_LT((schur - exact).norm(), 1e-6 * exact.norm());
  const Observability o = analyseObservability(schur, cs);
  EXPECT_TRUE(o.ok) << o.description;
  // The joint floor (the form before) is what made such a lidar "degenerate".
  const Eigen::MatrixXd joint = covarianceFromInformation(H, cs).bottomRightCorner(6, 6);
  EXPECT_FALSE(analyseObservability(joint, cs).ok);
}

TEST(MarginalCovariance, PoseDirectionWithoutDataIsDroppedExactly) {
  std::mt19937 rng(3);
  const Eigen::MatrixXd full = randomSpd(rng, 18, 1e6);
  // Pose blocks 0..11 where pose direction 0 has no information and no coupling at all.
  Eigen::MatrixXd H = full;
  H.row(0).setZero();
  H.col(0).setZero();
  Eigen::MatrixXd reduced(17, 17);
  reduced = H.bottomRightCorner(17, 17);
  const Eigen::MatrixXd exact = reduced.inverse().bottomRightCorner(6, 6);
  EXPECT_LT((marginalCovarianceFromInformation(H, 12) - exact).norm(), 1e-9 * exact.norm());
}

TEST(CoveringCovariance, CoversBothAndIsTightWhereOneDominates) {
  std::mt19937 rng(4);
  const Eigen::MatrixXd A = randomSpd(rng, 6, 1e-6), B = randomSpd(rng, 6, 1e-6);
  const Eigen::MatrixXd C = coveringCovariance(A, B);
  EXPECT_GT(minEigen(C - A), -1e-12 * A.norm());
  EXPECT_GT(minEigen(C - B), -1e-12 * B.norm());
  EXPECT_LT((coveringCovariance(A, 0.5 * A) - A).norm(), 1e-12 * A.norm());
  EXPECT_LT((coveringCovariance(A, 3.0 * A) - 3.0 * A).norm(), 1e-12 * A.norm());
  EXPECT_LT((coveringCovariance(A, Eigen::MatrixXd::Zero(6, 6)) - A).norm(), 1e-12 * A.norm());
}

TEST(EmpiricalSandwich, EqualsLaplaceWhenTheMeatIsTheInformation) {
  std::mt19937 rng(5);
  const Eigen::MatrixXd H = randomSpd(rng, 30, 1e6);
  const Eigen::MatrixXd laplace = marginalCovarianceFromInformation(H, 18);
  EXPECT_LT((marginalSandwich(H, H, 18) - laplace).norm(), 1e-9 * laplace.norm());
  EXPECT_LT((marginalSandwich(H, 4.0 * H, 18) - 4.0 * laplace).norm(), 1e-9 * laplace.norm());
}

// gradient_outer of RigProblem::linearize is sum_i g_i g_i^T of the features' own gradients:
// the same as the gradients of one-feature problems, outer-multiplied and summed.
TEST(EmpiricalSandwich, GradientOuterIsTheSumOfPerFeatureOuterProducts) {
  test::SyntheticRigSpec spec;
  spec.keyframes = 5;
  spec.lidars = 3;
  spec.planes = 12;
  const test::SyntheticRig rig = test::makeSyntheticRig(spec);
  std::mt19937 rng(6);
  RigState state = rig.truth;
  for (auto& T : state.T_B_L) T = T * test::randomPerturbation(rng, 0.002, 0.002);
  RigProblem all(rig.features, spec.keyframes, spec.lidars, {});
  all.updateWeights(state);
  double cost;
  Eigen::VectorXd J;
  Eigen::MatrixXd H, G;
  all.linearize(state, &cost, &J, &H, true, &G);
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(G.rows(), G.cols());
  for (const Feature& f : rig.features) {
    const Features one = {f};
    RigProblem p(one, spec.keyframes, spec.lidars, {});
    p.updateWeights(state);
    Eigen::VectorXd Ji;
    Eigen::MatrixXd Hi;
    p.linearize(state, &cost, &Ji, &Hi, true);
    sum += Ji * Ji.transpose();
  }
  ASSERT_GT(sum.norm(), 0.0);
  EXPECT_LT((G - sum).norm(), 1e-9 * sum.norm());
}

// At the solution of a rig whose only error is the modelled point noise, the empirical sandwich
// agrees with the Laplace form to the sampling error of the features' gradients.
TEST(EmpiricalSandwich, AgreesWithLaplaceUnderThePointNoiseModel) {
  test::SyntheticRigSpec spec;
  spec.keyframes = 10;
  spec.planes = 200;
  const test::SyntheticRig rig = test::makeSyntheticRig(spec);
  RigProblem problem(rig.features, spec.keyframes, spec.lidars, {});
  RigObjective objective(problem, rig.truth);
  ASSERT_TRUE(solveLm(objective, {}).converged());
  problem.updateWeights(objective.state());
  const ExtrinsicCovariance c = extrinsicCovariance(problem, objective.state());
  for (int k = 1; k < spec.lidars; ++k) {
    const Mat6 L = marginalBlock(c.laplace, c.index[k]), E = marginalBlock(c.empirical, c.index[k]);
    for (int a = 0; a < 6; ++a) {
      const double ratio = std::sqrt(E(a, a) / L(a, a));
      EXPECT_GT(ratio, 0.7) << "lidar " << k << " axis " << a;
      EXPECT_LT(ratio, 1.3) << "lidar " << k << " axis " << a;
    }
    EXPECT_GT(minEigen(c.block(k) - L), -1e-9 * L.norm());
    EXPECT_GT(minEigen(c.block(k) - E), -1e-9 * E.norm());
    const Mat6 P = marginalBlock(c.model, c.index[k]);  // eq. 52, isotropic noise: the Laplace form
    EXPECT_GT(minEigen(c.block(k) - P), -1e-9 * P.norm());
    EXPECT_LT((P - L).norm(), 0.05 * L.norm());
  }
}

// Stage 1 frees only poses the base lidar's own features pin: a keyframe whose base clusters all
// lie on planes with one normal can slide along them.
TEST(BasePinnedKeyframes, KeyframeSeeingParallelPlanesOnlyIsNotPinned) {
  test::SyntheticRigSpec spec;
  spec.keyframes = 6;
  spec.lidars = 2;
  spec.planes = 60;
  spec.observe_probability = 0.9;
  test::SyntheticRig rig = test::makeSyntheticRig(spec);
  const int weak = 3;
  // Keep keyframe 3's base observations only on planes within 5 deg of the first plane's normal.
  const Vec3 n0 = rig.plane_normals[0];
  for (std::size_t p = 0; p < rig.features.size(); ++p) {
    if (std::abs(rig.plane_normals[p].dot(n0)) > std::cos(5.0 * M_PI / 180.0)) continue;
    auto& obs = rig.features[p].observations;
    obs.erase(std::remove_if(obs.begin(), obs.end(),
                             [&](const ClusterObservation& o) { return o.keyframe == weak && o.lidar == 0; }),
              obs.end());
  }
  RigProblemSettings ps;
  ps.use_lidar = {1, 0};
  ps.extrinsic_free = {0, 0};
  const std::vector<char> pinned =
      basePinnedKeyframes(rig.features, spec.keyframes, spec.lidars, ps, rig.truth, 0.1 * M_PI / 180.0, 0.01);
  for (int j = 1; j < spec.keyframes; ++j) EXPECT_EQ(pinned[j], j != weak) << "keyframe " << j;
  EXPECT_EQ(pinned[0], 0) << "the gauge keyframe is never free";
}

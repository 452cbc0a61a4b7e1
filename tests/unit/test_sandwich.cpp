// Sandwich covariance (BALM2 eq. 52, Supplementary II-F): the cluster Jacobian L_c = dJ_x/dc_c
// against finite differences of the chained gradient, the low-rank assembly of B against the dense
// sum, the isotropic noise moment, and the pseudo-inverse treatment of unobservable directions.
#include <gtest/gtest.h>

#include "rigcal/core/covariance.h"
#include "rigcal/core/covariance_sandwich.h"
#include "rigcal/core/rig.h"
#include "rigcal/core/solver.h"
#include "support/numeric_diff.h"
#include "support/synthetic_rig.h"
#include "support/covariance_forms.h"

using namespace rigcal;

namespace {

test::SyntheticRig smallRig(unsigned seed) {
  test::SyntheticRigSpec spec;
  spec.keyframes = 6;
  spec.lidars = 3;
  spec.planes = 20;
  spec.points_per_cluster = 15;
  spec.yaw_sweep_deg = 300.0;
  spec.turntable_radius_m = 3.0;
  spec.wobble_deg = 20.0;
  spec.seed = seed;
  return test::makeSyntheticRig(spec);
}

// Entry r of c = [vech(P); v] of a cluster, moved by h (an off-diagonal entry moves both halves).
void perturbCoordinate(PointCluster* c, int r, double h) {
  if (r >= 6) {
    c->v(r - 6) += h;
    return;
  }
  const int a = kVechRow[r], b = kVechCol[r];
  c->P(a, b) += h;
  if (a != b) c->P(b, a) += h;
}

// Edge features (lines with 2 cm noise) seen by the rig's scans, for the two-eigenvalue cost.
Features edgeFeatures(const RigState& truth, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  Features out;
  for (int e = 0; e < 16; ++e) {
    const Vec3 centre = 8.0 * Vec3(n01(rng), n01(rng), 0.3 * n01(rng));
    const Vec3 dir = Vec3(n01(rng), n01(rng), n01(rng)).normalized();
    Feature f;
    f.kind = FeatureKind::kEdge;
    for (std::size_t j = 0; j < truth.T_W_B.size(); ++j)
      for (std::size_t k = 0; k < truth.T_B_L.size(); ++k) {
        if (u01(rng) > 0.5) continue;
        const SE3 G_inv = (truth.T_W_B[j] * truth.T_B_L[k]).inverse();
        ClusterObservation obs;
        obs.keyframe = static_cast<int>(j);
        obs.lidar = static_cast<int>(k);
        for (int p = 0; p < 15; ++p) {
          const Vec3 p_L = G_inv * (centre + (2.0 * u01(rng) - 1.0) * dir) +
                           0.02 * Vec3(n01(rng), n01(rng), n01(rng));
          obs.cluster.add(p_L);
          obs.noise.add(p_L, 0.02 * 0.02 * Mat3::Identity());
        }
        f.observations.push_back(obs);
      }
    if (f.observations.size() >= 2) out.push_back(std::move(f));
  }
  return out;
}

void checkClusterJacobian(RigProblemSettings settings, unsigned seed, bool edges = false) {
  const test::SyntheticRig rig = smallRig(seed);
  // The problem keeps a reference to the features: they are perturbed in place below.
  Features features = edges ? edgeFeatures(rig.truth, seed) : rig.features;
  std::mt19937 rng(seed + 7);
  const RigState state = test::perturbState(rig.truth, rng, 2.0, 0.1, 5.0, 0.2);
  settings.robust.kernel = RobustKernel::kHuber;
  settings.robust.scale = 1.0;
  RigProblem problem(features, 6, 3, settings);
  // Non-trivial robust weights, held fixed while the coordinates move.
  ASSERT_GT(problem.updateWeights(state), 0);
  const int n = problem.numParameters();
  const auto gradient = [&]() {
    double cost;
    Eigen::VectorXd J;
    Eigen::MatrixXd H;
    problem.linearize(state, &cost, &J, &H);
    return J;
  };
  int checked = 0;
  for (int i = 0; i < static_cast<int>(features.size()); i += 3) {
    const int V = static_cast<int>(features[i].observations.size());
    for (int o : {0, V / 2, V - 1}) {
      const Eigen::MatrixXd L = gradientClusterJacobian(problem, state, i, o);
      ASSERT_EQ(L.rows(), n);
      Eigen::MatrixXd L_num(n, 9);
      PointCluster& c = features[i].observations[o].cluster;
      const PointCluster original = c;
      for (int r = 0; r < 9; ++r) {
        // Step that moves the scatter A = P/N - m m^T by 1e-3 of its size (the eigen-gaps set the
        // curvature of J), for the fourth-order difference.
        const double a = original.scatter().trace();
        const double h = 1e-3 * original.N * a / (r < 6 ? 1.0 : original.mean().norm());
        Eigen::VectorXd g[4];
        const double steps[4] = {2.0 * h, h, -h, -2.0 * h};
        for (int s = 0; s < 4; ++s) {
          c = original;
          perturbCoordinate(&c, r, steps[s]);
          g[s] = gradient();
        }
        c = original;
        L_num.col(r) = (-g[0] + 8.0 * g[1] - 8.0 * g[2] + g[3]) / (12.0 * h);
      }
      ASSERT_GT(L_num.norm(), 0.0);
      EXPECT_LT(test::relativeError(L, L_num), 1e-6) << "feature " << i << " observation " << o;
      ++checked;
    }
  }
  EXPECT_GE(checked, 15);
}

}  // namespace

TEST(SandwichFiniteDiff, ClusterJacobianJointMatchesCentralDifferences) { checkClusterJacobian({}, 11); }

TEST(SandwichFiniteDiff, ClusterJacobianExtrinsicsOnlyMatchesCentralDifferences) {
  RigProblemSettings s;
  s.pose_free.assign(6, 0);
  checkClusterJacobian(s, 12);
}

TEST(SandwichFiniteDiff, ClusterJacobianOtherGaugeMatchesCentralDifferences) {
  RigProblemSettings s;
  s.gauge_keyframe = 4;
  checkClusterJacobian(s, 13);
}

TEST(SandwichFiniteDiff, ClusterJacobianEdgesMatchesCentralDifferences) {
  checkClusterJacobian({}, 14, /*edges=*/true);
}

TEST(SandwichMeat, LowRankAssemblyEqualsDenseSumOverClusters) {
  const test::SyntheticRig rig = smallRig(21);
  std::mt19937 rng(3);
  const RigState state = test::perturbState(rig.truth, rng, 1.0, 0.05, 2.0, 0.05);
  RigProblemSettings settings;
  settings.robust.scale = 1.0;
  RigProblem problem(rig.features, 6, 3, settings);
  problem.updateWeights(state);
  const int n = problem.numParameters();
  Eigen::MatrixXd B_dense = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < static_cast<int>(rig.features.size()); ++i)
    for (int o = 0; o < static_cast<int>(rig.features[i].observations.size()); ++o) {
      const Eigen::MatrixXd L = gradientClusterJacobian(problem, state, i, o);
      B_dense += L * rig.features[i].observations[o].noise.covariance * L.transpose();  // eq. 149
    }
  const Eigen::MatrixXd B = sandwichMeat(problem, state);
  EXPECT_LT(test::relativeError(B, B_dense), 1e-10);
}

TEST(SandwichNoise, IsotropicMomentFromCoordinateEqualsPointSum) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double sigma = 0.03;
  PointCluster c;
  ClusterNoise direct;
  for (int k = 0; k < 40; ++k) {
    const Vec3 p(10.0 + n01(rng), -4.0 + 2.0 * n01(rng), 1.5 + 0.1 * n01(rng));
    c.add(p);
    direct.add(p, sigma * sigma * Mat3::Identity());
  }
  const ClusterNoise from_moments = isotropicClusterNoise(c, sigma);
  EXPECT_LT((from_moments.covariance - direct.covariance).norm(), 1e-12 * direct.covariance.norm());
}

TEST(SandwichCovariance, PseudoInverseCapsUnobservableDirections) {
  // H = diag with one zero direction; B = 2 H: the observable part is 2 H^-1, the null direction
  // gets kUnobservableVariance in limit-scaled units, as covarianceFromInformation does.
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(6, 6);
  H.diagonal() << 4e6, 3e6, 2e6, 5e4, 0.0, 8e4;
  const Eigen::MatrixXd B = 2.0 * H;
  const CovarianceSettings cs;
  const Eigen::MatrixXd S = sandwichFromHessian(H, B, cs);
  for (int i : {0, 1, 2, 3, 5}) EXPECT_NEAR(S(i, i), 2.0 / H(i, i), 1e-9 * 2.0 / H(i, i));
  const double lim_t = cs.max_stddev_translation_m;
  EXPECT_NEAR(S(4, 4), kUnobservableVariance * lim_t * lim_t, 1e-9 * kUnobservableVariance * lim_t * lim_t);
  const Eigen::MatrixXd S_laplace = covarianceFromInformation(H / 2.0, cs);
  EXPECT_LT(test::relativeError(S, S_laplace), 1e-9);
}

TEST(SandwichCovariance, AgreesWithLaplaceForIsotropicNoiseAtTheSolution) {
  // Isotropic noise of the sigma the Laplace form is given: B ~ 2 sigma^2 H, so both forms agree
  // up to the residual curvature terms of H, of relative size ~ sigma^2 / patch extent^2 ~ 1e-3.
  test::SyntheticRigSpec spec;
  spec.keyframes = 8;
  spec.planes = 60;
  spec.seed = 31;
  const test::SyntheticRig rig = test::makeSyntheticRig(spec);
  std::mt19937 rng(9);
  const RigState initial = test::perturbState(rig.truth, rng, 2.0, 0.1, 5.0, 0.2);
  RigProblemSettings settings;
  settings.noise_sigma_m.assign(spec.lidars, spec.noise_m);
  RigProblem problem(rig.features, spec.keyframes, spec.lidars, settings);
  RigObjective objective(problem, initial);
  LmSettings lm;
  lm.max_iterations = 40;
  ASSERT_TRUE(solveLm(objective, lm).converged());
  const RigState& est = objective.state();
  problem.updateWeights(est);
  const Eigen::MatrixXd laplace = covarianceFromInformation(test::laplaceInformation(problem, est));
  const Eigen::MatrixXd sandwich = test::sandwichCovariance(problem, est);
  for (int k = 1; k < spec.lidars; ++k) {
    const Mat6 a = marginalBlock(sandwich, problem.extrinsicIndex(k));
    const Mat6 b = marginalBlock(laplace, problem.extrinsicIndex(k));
    EXPECT_LT((a - b).norm(), 2e-3 * b.norm()) << "lidar " << k;  // measured <= 5e-5
  }
}

// ctest-labels: slow
// Covariance consistency of the rig BA (BALM2 eq. 53): Monte Carlo over fresh noise, mean NEES / 6
// of every extrinsic within [0.7, 1.4]. Run with: ctest --test-dir build -R Nees --output-on-failure
#include <gtest/gtest.h>

#include <cstdio>

#include "core/covariance.h"
#include "core/rig.h"
#include "core/solver.h"
#include "support/synthetic_rig.h"

using namespace rigcal;

TEST(RigNees, LaplaceCovarianceIsConsistentOverMonteCarlo) {
  const int runs = 100;
  const int K = 4, M = 20;
  std::vector<double> nees(K, 0.0);
  for (int r = 0; r < runs; ++r) {
    test::SyntheticRigSpec spec;
    spec.seed = 1000 + r;  // fresh noise and geometry per run
    const test::SyntheticRig rig = test::makeSyntheticRig(spec);
    std::mt19937 rng(5000 + r);
    const RigState initial = test::perturbState(rig.truth, rng, 2.0, 0.1, 5.0, 0.2);
    RigProblemSettings settings;
    settings.noise_sigma_m.assign(K, spec.noise_m);
    RigProblem problem(rig.features, M, K, settings);
    RigObjective objective(problem, initial);
    LmSettings lm;
    lm.max_iterations = 40;
    const LmResult res = solveLm(objective, lm);
    ASSERT_TRUE(res.converged()) << res.briefReport();
    const RigState& est = objective.state();
    problem.updateWeights(est);
    const Eigen::MatrixXd I = laplaceInformation(problem, est);
    const Eigen::MatrixXd full = covarianceFromInformation(I);
    for (int k = 1; k < K; ++k) {
      const Mat6 cov = marginalBlock(full, problem.extrinsicIndex(k));
      const Vec6 d = boxminus(rig.truth.T_B_L[k], est.T_B_L[k]);  // T_true = T_est [+] d
      nees[k] += d.dot(cov.ldlt().solve(d)) / runs;
    }
  }
  std::printf("mean NEES / 6 per lidar (Laplace form):\n");
  for (int k = 1; k < K; ++k) {
    std::printf("  lidar %d: %.3f\n", k, nees[k] / 6.0);
    EXPECT_GE(nees[k] / 6.0, 0.7);
    EXPECT_LE(nees[k] / 6.0, 1.4);
  }
}

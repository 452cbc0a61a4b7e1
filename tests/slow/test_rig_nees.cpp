// ctest-labels: slow
// Covariance consistency of the rig BA (BALM2 eq. 53): Monte Carlo over fresh noise and geometry,
// mean NEES / 6 of every extrinsic within [0.7, 1.4], for the Laplace form 2 sigma^2 H^-1 and the
// sandwich form H^-1 B H^-1 (eq. 52), with isotropic point noise and with a range/angle noise model.
// Run with: ctest --test-dir build -R Nees --output-on-failure
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>

#include "rigcal/core/covariance.h"
#include "rigcal/core/covariance_sandwich.h"
#include "rigcal/core/noise_estimate.h"
#include "rigcal/core/rig.h"
#include "rigcal/core/solver.h"
#include "support/synthetic_rig.h"
#include "support/covariance_forms.h"

using namespace rigcal;

namespace {

enum Form { kLaplace, kLaplaceEstimated, kSandwich, kReported, kForms };
const char* const kFormNames[kForms] = {"Laplace (sigma = s_r)", "Laplace (sigma estimated)",
                                        "sandwich", "reported (covering)"};

struct NeesTable {
  std::vector<std::array<double, kForms>> mean_nees6;  ///< per lidar, mean NEES / 6 per form
  std::vector<double> mean_sigma_estimate_m;           ///< per lidar, mean chi-square sigma
};

// `runs` Monte Carlo runs of the 4-lidar, 20-keyframe, 150-plane rig; models: the
// per-lidar point noise (nullptr: isotropic spec.noise_m). The Laplace form is given sigma_m.
NeesTable monteCarlo(int runs, const std::vector<PointNoiseModel>* models, double sigma_m) {
  const int K = 4, M = 20;
  NeesTable table;
  table.mean_nees6.assign(K, {0.0, 0.0, 0.0});
  table.mean_sigma_estimate_m.assign(K, 0.0);
  std::vector<PointNoiseModel> models_copy = models ? *models : std::vector<PointNoiseModel>{};
  for (int r = 0; r < runs; ++r) {
    test::SyntheticRigSpec spec;
    spec.seed = 1000 + r;  // fresh noise and geometry per run
    spec.noise_m = sigma_m;
    const test::SyntheticRig rig = test::makeSyntheticRig(spec, models ? &models_copy : nullptr);
    std::mt19937 rng(5000 + r);
    const RigState initial = test::perturbState(rig.truth, rng, 2.0, 0.1, 5.0, 0.2);
    RigProblemSettings settings;
    settings.noise_sigma_m.assign(K, sigma_m);
    settings.num_threads = 2;  // results are identical for any thread count
    RigProblem problem(rig.features, M, K, settings);
    RigObjective objective(problem, initial);
    LmSettings lm;
    lm.max_iterations = 40;
    const LmResult res = solveLm(objective, lm);
    EXPECT_TRUE(res.converged()) << res.briefReport();
    const RigState& est = objective.state();
    problem.updateWeights(est);

    // The Laplace form again with the chi-square noise level of each lidar.
    const NoiseLevel level = estimateNoiseLevel(problem, est);
    RigProblemSettings settings_est = settings;
    settings_est.noise_sigma_m = level.sigma_m;
    RigProblem problem_est(rig.features, M, K, settings_est);
    problem_est.updateWeights(est);

    Eigen::MatrixXd cov[kForms];
    cov[kLaplace] = covarianceFromInformation(test::laplaceInformation(problem, est));
    cov[kLaplaceEstimated] = covarianceFromInformation(test::laplaceInformation(problem_est, est));
    cov[kSandwich] = test::sandwichCovariance(problem, est);
    // What rigcal calibrate reports: poses marginalised first, covering of the three forms.
    const ExtrinsicCovariance reported = extrinsicCovariance(problem, est);
    for (int k = 1; k < K; ++k) {
      const Vec6 d = boxminus(rig.truth.T_B_L[k], est.T_B_L[k]);  // T_true = T_est [+] d
      for (int f = 0; f < kForms; ++f) {
        const Mat6 c = f == kReported ? reported.block(k) : marginalBlock(cov[f], problem.extrinsicIndex(k));
        table.mean_nees6[k][f] += d.dot(c.ldlt().solve(d)) / 6.0 / runs;
      }
      table.mean_sigma_estimate_m[k] += level.sigma_m[k] / runs;
    }
  }
  return table;
}

void printTable(const char* title, const NeesTable& t) {
  std::printf("mean NEES / 6 per lidar, %s:\n  lidar", title);
  for (const char* name : kFormNames) std::printf(" | %26s", name);
  std::printf(" | sigma estimate [mm]\n");
  for (std::size_t k = 1; k < t.mean_nees6.size(); ++k) {
    std::printf("  %5zu", k);
    for (double v : t.mean_nees6[k]) std::printf(" | %26.3f", v);
    std::printf(" | %.2f\n", 1000.0 * t.mean_sigma_estimate_m[k]);
  }
}

}  // namespace

TEST(RigNees, IsotropicNoiseLaplaceAndSandwichConsistentOverMonteCarlo) {
  const NeesTable t = monteCarlo(100, nullptr, 0.02);
  printTable("isotropic noise 0.02 m, 100 runs", t);
  for (std::size_t k = 1; k < t.mean_nees6.size(); ++k)
    for (int f : {kLaplace, kSandwich, kReported}) {
      EXPECT_GE(t.mean_nees6[k][f], 0.7) << kFormNames[f] << " lidar " << k;
      EXPECT_LE(t.mean_nees6[k][f], 1.4) << kFormNames[f] << " lidar " << k;
    }
}

TEST(RigNees, RangeAngleNoiseSandwichConsistentOverMonteCarlo) {
  // s_r = 0.02 m along the ray, s_a = 0.1 deg across it: the Laplace form with sigma = s_r
  // misjudges the noise along the plane normals; the sandwich uses the clusters' noise moments.
  const PointNoiseModel model{0.02, 0.1 * M_PI / 180.0};
  const std::vector<PointNoiseModel> models(4, model);
  const NeesTable t = monteCarlo(100, &models, model.range_sigma_m);
  printTable("range/angle noise s_r = 0.02 m, s_a = 0.1 deg, 100 runs", t);
  for (std::size_t k = 1; k < t.mean_nees6.size(); ++k)
    for (int f : {kSandwich, kReported}) {
      EXPECT_GE(t.mean_nees6[k][f], 0.7) << kFormNames[f] << " lidar " << k;
      EXPECT_LE(t.mean_nees6[k][f], 1.4) << kFormNames[f] << " lidar " << k;
    }
}

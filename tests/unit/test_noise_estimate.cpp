// Noise level per lidar: the chi-square estimate from the residuals at the
// solution recovers the simulated per-lidar sigma; given levels are passed through.
#include <gtest/gtest.h>

#include <cmath>

#include "rigcal/core/noise_estimate.h"
#include "rigcal/core/rig.h"
#include "rigcal/core/solver.h"
#include "support/synthetic_rig.h"

using namespace rigcal;

TEST(RigNoiseEstimate, ChiSquareRecoversPerLidarSigmaWithinFivePercent) {
  // Different range/angle noise per lidar. The truth of lidar k's level is the mean variance of
  // its points along their plane's normal, n_L^T (sum_p Sigma_p) n_L per cluster: the lower-right
  // block of the cluster noise moment is sum_p Sigma_p (rows dv of eq. 134).
  std::vector<PointNoiseModel> models = {
      {0.010, 0.0010}, {0.020, 0.0017}, {0.030, 0.0}, {0.015, 0.0005}};
  test::SyntheticRigSpec spec;
  spec.keyframes = 10;
  spec.planes = 80;
  spec.seed = 41;
  const test::SyntheticRig rig = test::makeSyntheticRig(spec, &models);
  std::vector<double> var_sum(spec.lidars, 0.0), points(spec.lidars, 0.0);
  for (const Feature& f : rig.features) {
    const Vec3& n_W = rig.plane_normals[f.label];
    for (const auto& c : f.observations) {
      const SE3 G = rig.truth.T_W_B[c.keyframe] * rig.truth.T_B_L[c.lidar];
      const Vec3 n_L = G.linear().transpose() * n_W;
      var_sum[c.lidar] += n_L.dot(c.noise.covariance.bottomRightCorner<3, 3>() * n_L);
      points[c.lidar] += c.cluster.N;
    }
  }
  std::mt19937 rng(17);
  const RigState initial = test::perturbState(rig.truth, rng, 2.0, 0.1, 5.0, 0.2);
  RigProblemSettings settings;
  settings.noise_sigma_m.assign(spec.lidars, 0.02);
  RigProblem problem(rig.features, spec.keyframes, spec.lidars, settings);
  RigObjective objective(problem, initial);
  LmSettings lm;
  lm.max_iterations = 40;
  ASSERT_TRUE(solveLm(objective, lm).converged());

  const NoiseLevel level = estimateNoiseLevel(problem, objective.state());
  ASSERT_EQ(level.sigma_m.size(), models.size());
  for (int k = 0; k < spec.lidars; ++k) {
    const double truth = std::sqrt(var_sum[k] / points[k]);
    EXPECT_TRUE(level.estimated(k));
    EXPECT_GT(level.dof[k], 0.0);
    EXPECT_LT(level.dof[k], 0.05 * level.points[k]);
    EXPECT_NEAR(level.sigma_m[k] / truth, 1.0, 0.05) << "lidar " << k << " truth " << truth;
  }
  // The dof shares add up to the fitted parameters: 3 per plane plus every free block.
  double total = 0.0;
  for (double d : level.dof) total += d;
  int planes = 0;
  std::vector<int> idx;
  for (int i = 0; i < static_cast<int>(rig.features.size()); ++i)
    planes += problem.worldClusters(objective.state(), i, &idx).size() >= 2;
  EXPECT_NEAR(total, 3.0 * planes + problem.numParameters(), 1e-6);
}

TEST(RigNoiseEstimate, GivenLevelsPassThroughAndSmallLidarsFallBack) {
  test::SyntheticRigSpec spec;
  spec.keyframes = 4;
  spec.lidars = 3;
  spec.planes = 30;
  spec.seed = 43;
  const test::SyntheticRig rig = test::makeSyntheticRig(spec);
  RigProblem problem(rig.features, spec.keyframes, spec.lidars, {});
  NoiseLevelSettings s;
  s.given_sigma_m = {0.0, 0.05, -1.0};  // lidar 1 given; 0 and 2 estimated
  const NoiseLevel a = estimateNoiseLevel(problem, rig.truth, s);
  EXPECT_EQ(a.source[1], NoiseLevelSource::kGiven);
  EXPECT_DOUBLE_EQ(a.sigma_m[1], 0.05);
  EXPECT_GT(a.estimated_sigma_m[1], 0.0);  // still reported for comparison
  EXPECT_TRUE(a.estimated(0));
  EXPECT_TRUE(a.estimated(2));
  EXPECT_NEAR(a.sigma_m[0] / spec.noise_m, 1.0, 0.05);  // isotropic: the spec's sigma

  s.min_redundancy = 1e9;  // nothing is estimable
  s.fallback_sigma_m = 0.04;
  const NoiseLevel b = estimateNoiseLevel(problem, rig.truth, s);
  EXPECT_EQ(b.source[0], NoiseLevelSource::kFallback);
  EXPECT_DOUBLE_EQ(b.sigma_m[0], 0.04);
  EXPECT_EQ(b.source[1], NoiseLevelSource::kGiven);
}

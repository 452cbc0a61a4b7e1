// Does the data hold the trajectory together (core/connectivity.h): the Fisher information of the
// plane residuals, the marginal pose test, and the group that slides as a whole across a gap.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

#include "rigcal/core/connectivity.h"
#include "rigcal/core/covariance.h"
#include "rigcal/core/stages.h"
#include "rigcal/pipeline/trajectory_check.h"
#include "support/synthetic_rig.h"
#include "support/covariance_forms.h"

using namespace rigcal;

namespace {

// Keyframes [first_group, M) are tied to [0, first_group) only by planes within 5 deg of one
// normal: every other feature loses its observations on one side of the gap.
void tieGroupByOneOrientation(test::SyntheticRig* rig, int first_group) {
  const Vec3 n0 = rig->plane_normals[0];
  Features kept;
  for (std::size_t p = 0; p < rig->features.size(); ++p) {
    Feature f = rig->features[p];
    const bool floor = std::abs(rig->plane_normals[static_cast<std::size_t>(f.label)].dot(n0)) >
                       std::cos(5.0 * M_PI / 180.0);
    if (!floor) {
      int before = 0, after = 0;
      for (const auto& o : f.observations) (o.keyframe < first_group ? before : after)++;
      const bool keep_before = before >= after;
      auto& obs = f.observations;
      obs.erase(std::remove_if(obs.begin(), obs.end(),
                               [&](const ClusterObservation& o) { return (o.keyframe < first_group) != keep_before; }),
                obs.end());
    }
    if (f.observations.size() >= 2) kept.push_back(std::move(f));
  }
  rig->features = std::move(kept);
}

test::SyntheticRigSpec spec() {
  test::SyntheticRigSpec s;
  s.keyframes = 8;
  s.lidars = 2;
  s.planes = 120;
  s.observe_probability = 0.8;
  return s;
}

}  // namespace

// At the noise-free truth the Hessian of the eigenvalue cost is 2 J^T J with the plane profiled
// out, so the Laplace information equals the Fisher information.
TEST(PlaneFisherInformation, EqualsLaplaceInformationAtTheNoiseFreeTruth) {
  test::SyntheticRigSpec s = spec();
  s.noise_m = 1e-7;
  const test::SyntheticRig rig = test::makeSyntheticRig(s);
  RigProblemSettings ps;
  ps.noise_sigma_m = {0.02, 0.03};
  RigProblem problem(rig.features, s.keyframes, s.lidars, ps);
  problem.updateWeights(rig.truth);
  const Eigen::MatrixXd F = planeFisherInformation(problem, rig.truth);
  const Eigen::MatrixXd L = test::laplaceInformation(problem, rig.truth);
  ASSERT_EQ(F.rows(), L.rows());
  EXPECT_LT((F - L).norm(), 1e-5 * L.norm());
}

// Away from the optimum the Hessian goes indefinite; the Fisher information stays PSD.
TEST(PlaneFisherInformation, IsPositiveSemiDefiniteAtAPerturbedState) {
  const test::SyntheticRig rig = test::makeSyntheticRig(spec());
  std::mt19937 rng(3);
  const RigState start = test::perturbState(rig.truth, rng, 2.0, 0.1, 5.0, 0.2);
  RigProblem problem(rig.features, 8, 2, {});
  problem.updateWeights(start);
  const Eigen::MatrixXd F = planeFisherInformation(problem, start);
  const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(F).eigenvalues();
  EXPECT_GE(ev.minCoeff(), -1e-9 * ev.maxCoeff());
}

TEST(KeyframeConnectivity, WellTiedSweepHoldsEveryPose) {
  const test::SyntheticRig rig = test::makeSyntheticRig(spec());
  RigProblem problem(rig.features, 8, 2, {});
  problem.updateWeights(rig.truth);
  const KeyframeConnectivity c = keyframeConnectivity(problem, rig.truth);
  EXPECT_TRUE(c.ok());
  EXPECT_EQ(c.num_components, 1);
  for (int j = 1; j < 8; ++j) EXPECT_TRUE(c.pinned[j]) << "keyframe " << j;
  EXPECT_FALSE(c.free[0]) << "the gauge keyframe is not a free block";
  EXPECT_TRUE(c.looseGroups().empty());
}

// The mlcc-scene2 failure in miniature: each pose of the group is pinned by its neighbours in the
// group (the conditional test passes), but the group is tied to the rest only by planes of one
// orientation and can slide along them as a whole (the marginal test fails every pose of it).
TEST(KeyframeConnectivity, GroupTiedByPlanesOfOneOrientationIsNotHeld) {
  test::SyntheticRig rig = test::makeSyntheticRig(spec());
  tieGroupByOneOrientation(&rig, 4);
  RigProblemSettings ps;
  ps.use_lidar = {1, 0};
  ps.extrinsic_free = {0, 0};
  RigProblem problem(rig.features, 8, 2, ps);
  problem.updateWeights(rig.truth);
  // The conditional test (the others held) passes every pose.
  const Eigen::MatrixXd F = planeFisherInformation(problem, rig.truth);
  Vec6 lim;
  lim << Vec3::Constant(0.1 * M_PI / 180.0), Vec3::Constant(0.01);
  for (int j = 1; j < 8; ++j) {
    const Mat6 S = lim.asDiagonal() * F.block<6, 6>(problem.poseIndex(j), problem.poseIndex(j)) * lim.asDiagonal();
    EXPECT_GE(Eigen::SelfAdjointEigenSolver<Mat6>(S).eigenvalues()(0), 1.0) << "keyframe " << j;
  }
  const KeyframeConnectivity c = keyframeConnectivity(problem, rig.truth);
  EXPECT_EQ(c.num_components, 1) << "the floor planes still link the group";
  EXPECT_FALSE(c.ok());
  for (int j = 1; j < 8; ++j) EXPECT_EQ(c.pinned[j], j < 4) << "keyframe " << j;
  ASSERT_EQ(c.looseGroups().size(), 1u);
  EXPECT_EQ(c.looseGroups()[0], std::make_pair(4, 7));
  // basePinnedKeyframes (stage 1) frees the same poses.
  const std::vector<char> pinned = basePinnedKeyframes(rig.features, 8, 2, ps, rig.truth, 0.1 * M_PI / 180.0, 0.01);
  for (int j = 0; j < 8; ++j) EXPECT_EQ(pinned[j], j > 0 && j < 4) << "keyframe " << j;
}

// With every lidar the group may be held again: the second lidar's features were not cut.
TEST(KeyframeConnectivity, AnotherLidarCanHoldTheGroup) {
  test::SyntheticRig rig = test::makeSyntheticRig(spec());
  // Cut only the base lidar's observations across the gap.
  const Vec3 n0 = rig.plane_normals[0];
  for (auto& f : rig.features) {
    if (std::abs(rig.plane_normals[static_cast<std::size_t>(f.label)].dot(n0)) > std::cos(5.0 * M_PI / 180.0)) continue;
    int before = 0, after = 0;
    for (const auto& o : f.observations)
      if (o.lidar == 0) (o.keyframe < 4 ? before : after)++;
    const bool keep_before = before >= after;
    auto& obs = f.observations;
    obs.erase(std::remove_if(obs.begin(), obs.end(),
                             [&](const ClusterObservation& o) { return o.lidar == 0 && (o.keyframe < 4) != keep_before; }),
              obs.end());
  }
  RigProblem problem(rig.features, 8, 2, {});
  problem.updateWeights(rig.truth);
  EXPECT_TRUE(keyframeConnectivity(problem, rig.truth).ok());
}

TEST(KeyframeConnectivity, GroupWithoutSharedFeaturesIsAnotherComponent) {
  test::SyntheticRig rig = test::makeSyntheticRig(spec());
  for (auto& f : rig.features) {
    int before = 0, after = 0;
    for (const auto& o : f.observations) (o.keyframe < 6 ? before : after)++;
    const bool keep_before = before >= after;
    auto& obs = f.observations;
    obs.erase(std::remove_if(obs.begin(), obs.end(),
                             [&](const ClusterObservation& o) { return (o.keyframe < 6) != keep_before; }),
              obs.end());
  }
  RigProblem problem(rig.features, 8, 2, {});
  problem.updateWeights(rig.truth);
  const KeyframeConnectivity c = keyframeConnectivity(problem, rig.truth);
  EXPECT_GE(c.num_components, 2);
  for (int j = 0; j < 8; ++j) EXPECT_EQ(c.component[j] == 0, j < 6) << "keyframe " << j;
  EXPECT_FALSE(c.ok());
  ASSERT_EQ(c.looseGroups().size(), 1u);
  EXPECT_EQ(c.looseGroups()[0], std::make_pair(6, 7));
}

// The pipeline's wording: one warning per loose run of keyframes, named by index and stamp.
TEST(TrajectoryCheck, NamesTheLooseGroupByStamp) {
  test::SyntheticRig rig = test::makeSyntheticRig(spec());
  tieGroupByOneOrientation(&rig, 4);
  RigProblemSettings ps;
  ps.use_lidar = {1, 0};
  ps.extrinsic_free = {0, 0};
  RigProblem problem(rig.features, 8, 2, ps);
  problem.updateWeights(rig.truth);
  std::vector<std::int64_t> stamps;
  for (int j = 0; j < 8; ++j) stamps.push_back(1'000'000'000LL * (j + 1));
  const TrajectoryCheck t = checkTrajectory(problem, rig.truth, stamps, {});
  EXPECT_FALSE(t.ok);
  ASSERT_EQ(t.warnings.size(), 1u);
  EXPECT_NE(t.warnings[0].find("keyframes 4-7 (5.000 s to 8.000 s)"), std::string::npos) << t.warnings[0];
  EXPECT_GT(t.worst_stddev_translation_m, 0.01);
}

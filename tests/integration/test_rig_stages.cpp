// The stage runner with a ground-truth association callback, and stage 1's connectivity rule.
#include <gtest/gtest.h>

#include "rigcal/core/stages.h"
#include "support/synthetic_rig.h"

using namespace rigcal;

TEST(RigStages, ScheduleWithGroundTruthAssociationRecoversExtrinsics) {
  test::SyntheticRigSpec spec;
  const test::SyntheticRig rig = test::makeSyntheticRig(spec);
  std::mt19937 rng(21);
  const RigState initial = test::perturbState(rig.truth, rng, 2.0, 0.1, 5.0, 0.2);
  int calls = 0;
  ScheduleSettings s;
  s.rounds = 2;
  const ScheduleResult r = runSchedule(initial, spec.keyframes, spec.lidars,
                                       [&](const RigState&, int) {
                                         ++calls;
                                         return rig.features;
                                       },
                                       s);
  EXPECT_EQ(calls, 6);  // re-associated before each of 3 stages in 2 rounds
  ASSERT_EQ(r.runs.size(), 6u);
  EXPECT_EQ(r.runs[0].stage, Stage::kPosesOnly);
  EXPECT_TRUE(r.converged);
  for (int k = 1; k < spec.lidars; ++k) {
    EXPECT_LT(rotationDistance(r.state.T_B_L[k], rig.truth.T_B_L[k]) * 180 / M_PI, 0.05);
    EXPECT_LT(translationDistance(r.state.T_B_L[k], rig.truth.T_B_L[k]), 0.005);
  }
  // Stage 1 moved poses but no extrinsic; stage 2 no pose.
  EXPECT_GT(r.runs[0].free_poses, 0);
  EXPECT_EQ(r.runs[1].free_poses, 0);
}

TEST(RigStages, PosesOnlyMovesOnlyBaseConnectedKeyframes) {
  // Base lidar features link keyframes {0,1,2} and {3,4}; keyframe 5 has none.
  Features features;
  auto feature = [](std::vector<std::pair<int, int>> obs) {
    Feature f;
    for (auto [j, k] : obs) {
      ClusterObservation o{j, k, {}, {}};
      o.cluster.add(Vec3(1, 0, 0));
      f.observations.push_back(o);
    }
    return f;
  };
  features.push_back(feature({{0, 0}, {1, 0}}));
  features.push_back(feature({{1, 0}, {2, 0}, {3, 1}}));
  features.push_back(feature({{3, 0}, {4, 0}}));
  features.push_back(feature({{2, 1}, {5, 1}}));
  const std::vector<char> c = baseConnectedKeyframes(features, 6, 0);
  EXPECT_EQ(c, (std::vector<char>{1, 1, 1, 0, 0, 0}));
}

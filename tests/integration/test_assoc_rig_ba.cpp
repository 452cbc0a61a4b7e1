// End to end: voxel association + rig BA with re-association between rounds. From
// extrinsics 5 deg / 0.2 m off and poses 2 deg / 0.1 m off, car-roof-4 in the room: the staged,
// coarse-to-fine optimisation must recover every extrinsic within 0.05 deg / 5 mm.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "rigcal/core/rig.h"
#include "rigcal/core/solver.h"
#include "rigcal/core/voxel/association.h"
#include "rigcal/sim/simulator.h"

using namespace rigcal;

namespace {

constexpr double kDeg = M_PI / 180.0;

struct ExtrinsicError {
  double rot_deg = 0.0, trans_m = 0.0;
};

ExtrinsicError maxExtrinsicError(const RigState& est, const sim::SimulationResult& r) {
  ExtrinsicError e;
  for (std::size_t k = 1; k < r.lidars.size(); ++k) {
    e.rot_deg = std::max(e.rot_deg, rotationDistance(est.T_B_L[k], r.lidars[k].T_B_L) / kDeg);
    e.trans_m = std::max(e.trans_m, translationDistance(est.T_B_L[k], r.lidars[k].T_B_L));
  }
  return e;
}

// One stage: solve with the given free blocks and lidars on the features associated at `state`.
LmResult solveStage(const Features& features, int M, int K, const std::vector<double>& sigma_m, bool poses,
                    bool extrinsics, bool base_only, RigState* state) {
  RigProblemSettings ps;
  ps.noise_sigma_m = sigma_m;
  ps.num_threads = 2;
  ps.pose_free.assign(static_cast<std::size_t>(M), poses ? 1 : 0);
  ps.extrinsic_free.assign(static_cast<std::size_t>(K), extrinsics ? 1 : 0);
  ps.extrinsic_free[0] = 0;
  if (base_only) {
    ps.use_lidar.assign(static_cast<std::size_t>(K), 0);
    ps.use_lidar[0] = 1;
  }
  RigProblem problem(features, M, K, ps);
  RigObjective objective(problem, *state);
  LmSettings lm;
  lm.max_iterations = 15;
  const LmResult result = solveLm(objective, lm);
  *state = objective.state();
  return result;
}

}  // namespace

TEST(AssocRigBa, StagedReassociationRecoversCarRoof4InRoom) {
  sim::SimulationSettings s;
  s.rig = sim::builtinRig("car-roof-4");
  s.scene.kind = sim::SceneKind::kRoom;
  s.sweep.wobble_deg = 2.0;  // roll/pitch excitation: every extrinsic direction observable
  s.num_threads = 2;
  const sim::SimulationResult r = sim::simulate(s);
  ASSERT_TRUE(r.ok) << r.message;
  const int M = static_cast<int>(r.keyframe_stamps_ns.size());
  const int K = static_cast<int>(r.lidars.size());

  RigState state;
  AssociationInput in;
  VoxelSettings vs;
  vs.num_threads = 2;
  std::vector<double> sigma_m;
  for (int j = 0; j < M; ++j) {
    const SE3 T = r.T_W_B(r.keyframe_stamps_ns[static_cast<std::size_t>(j)]);
    state.T_W_B.push_back(j == 0 ? T : sim::perturbExtrinsic(T, 2.0, 0.1, 300 + static_cast<std::uint64_t>(j)));
  }
  for (int k = 0; k < K; ++k) {
    const sim::SimulatedLidar& l = r.lidars[static_cast<std::size_t>(k)];
    state.T_B_L.push_back(k == 0 ? l.T_B_L : sim::perturbExtrinsic(l.T_B_L, 5.0, 0.2, 400 + static_cast<std::uint64_t>(k)));
    vs.noise_models.push_back(PointNoiseModel{l.range_sigma_m, l.angle_sigma_deg * kDeg});
    sigma_m.push_back(l.range_sigma_m);
    for (int j = 0; j < M; ++j) in.scans.push_back(ScanRef{j, k, &l.scans[static_cast<std::size_t>(j)]});
  }
  const ExtrinsicError e0 = maxExtrinsicError(state, r);
  EXPECT_GT(e0.rot_deg, 4.9);

  VoxelAssociator associator(vs);
  auto associate = [&](std::size_t round) {
    in.T_W_B = state.T_W_B;
    in.T_B_L = state.T_B_L;
    AssociationResult a = associator.associate(in, round);
    EXPECT_TRUE(a.ok()) << a.message;
    return a;
  };

  // Stages of DESIGN.md: base poses from the base lidar, then extrinsics, then joint; the
  // association is redone before every stage, coarse to fine through the schedule.
  const int rounds = 3;
  for (int round = 0; round < rounds; ++round) {
    const std::size_t sched = static_cast<std::size_t>(round);
    const AssociationResult a1 = associate(sched);
    solveStage(a1.features, M, K, sigma_m, true, false, true, &state);
    const AssociationResult a2 = associate(sched);
    solveStage(a2.features, M, K, sigma_m, false, true, false, &state);
    const AssociationResult a3 = associate(sched);
    const LmResult joint = solveStage(a3.features, M, K, sigma_m, true, true, false, &state);
    const ExtrinsicError e = maxExtrinsicError(state, r);
    std::printf("[ round %d ] features %zu/%zu/%zu purity %.4f joint %s | max extrinsic error %.4f deg %.2f mm\n",
                round, a1.features.size(), a2.features.size(), a3.features.size(), associationPurity(a3.labels),
                toString(joint.status), e.rot_deg, 1e3 * e.trans_m);
  }
  const ExtrinsicError e = maxExtrinsicError(state, r);
  EXPECT_LT(e.rot_deg, 0.05);
  EXPECT_LT(e.trans_m, 0.005);
  for (int k = 1; k < K; ++k) {
    const sim::SimulatedLidar& l = r.lidars[static_cast<std::size_t>(k)];
    EXPECT_LT(rotationDistance(state.T_B_L[static_cast<std::size_t>(k)], l.T_B_L) / kDeg, 0.05) << l.name;
    EXPECT_LT(translationDistance(state.T_B_L[static_cast<std::size_t>(k)], l.T_B_L), 0.005) << l.name;
  }
}

// The pose BA of BALM2 section VI-A and the rig BA recovery, gauge, robustness and staging tests.
#include <gtest/gtest.h>

#include "rigcal/core/rig.h"
#include "rigcal/core/solver.h"
#include "support/synthetic_rig.h"

using namespace rigcal;

namespace {

struct Errors {
  double max_rot_deg = 0.0, max_trans_m = 0.0, rms_rot_deg = 0.0, rms_trans_m = 0.0;
};

Errors extrinsicErrors(const RigState& est, const RigState& truth) {
  Errors e;
  for (std::size_t k = 1; k < truth.T_B_L.size(); ++k) {
    e.max_rot_deg = std::max(e.max_rot_deg, rotationDistance(est.T_B_L[k], truth.T_B_L[k]) * 180 / M_PI);
    e.max_trans_m = std::max(e.max_trans_m, translationDistance(est.T_B_L[k], truth.T_B_L[k]));
  }
  return e;
}

// Pose errors after aligning the gauge (W is the first keyframe in both).
Errors poseErrors(const RigState& est, const RigState& truth) {
  Errors e;
  const std::size_t M = truth.T_W_B.size();
  for (std::size_t j = 0; j < M; ++j) {
    const double r = rotationDistance(est.T_W_B[j], truth.T_W_B[j]) * 180 / M_PI;
    const double t = translationDistance(est.T_W_B[j], truth.T_W_B[j]);
    e.rms_rot_deg += r * r / M;
    e.rms_trans_m += t * t / M;
  }
  e.rms_rot_deg = std::sqrt(e.rms_rot_deg);
  e.rms_trans_m = std::sqrt(e.rms_trans_m);
  return e;
}

LmResult solve(const Features& features, int M, int K, const RigProblemSettings& settings,
               const RigState& initial, RigState* out, int max_iterations = 30, bool tight = false) {
  RigProblem problem(features, M, K, settings);
  RigObjective objective(problem, initial);
  LmSettings lm;
  lm.max_iterations = max_iterations;
  if (tight) {  // converge to round-off, so that two runs can be compared to 1e-9
    lm.max_iterations = 60;
    lm.step_tolerance_rad = lm.step_tolerance_m = 1e-11;
    lm.relative_cost_tolerance = 0.0;
  }
  const LmResult r = solveLm(objective, lm);
  *out = objective.state();
  return r;
}

test::SyntheticRigSpec poseBaSpec() {
  // BALM2 section VI-A: M_f = M_p = N = 40, noise 0.05 m.
  test::SyntheticRigSpec spec;
  spec.keyframes = 40;
  spec.lidars = 1;
  spec.planes = 40;
  spec.points_per_cluster = 40;
  spec.noise_m = 0.05;
  spec.observe_probability = 1.0;
  spec.turntable_radius_m = 2.0;
  spec.patch_half_size_m = 3.0;
  return spec;
}

}  // namespace

TEST(PoseBa, RecoversPosesFromTwoDegreesTenCentimetres) {
  const test::SyntheticRig rig = test::makeSyntheticRig(poseBaSpec());
  std::mt19937 rng(7);
  const RigState initial = test::perturbState(rig.truth, rng, 2.0, 0.1, 0.0, 0.0);
  RigState est;
  const LmResult r = solve(rig.features, 40, 1, {}, initial, &est, 10);
  EXPECT_TRUE(r.converged()) << r.briefReport();
  EXPECT_LE(r.iterations, 10);
  const Errors e0 = poseErrors(initial, rig.truth), e = poseErrors(est, rig.truth);
  EXPECT_LT(e.rms_rot_deg, 0.2) << "from " << e0.rms_rot_deg;
  EXPECT_LT(e.rms_trans_m, 0.02) << "from " << e0.rms_trans_m;
}

TEST(PoseBa, OneAndTwoThreadsGiveSamePoses) {
  const test::SyntheticRig rig = test::makeSyntheticRig(poseBaSpec());
  std::mt19937 rng(8);
  const RigState initial = test::perturbState(rig.truth, rng, 2.0, 0.1, 0.0, 0.0);
  RigProblemSettings s1, s2;
  s1.num_threads = 1;
  s2.num_threads = 2;
  RigState a, b;
  solve(rig.features, 40, 1, s1, initial, &a);
  solve(rig.features, 40, 1, s2, initial, &b);
  for (int j = 0; j < 40; ++j)
    EXPECT_LT((a.T_W_B[j].matrix() - b.T_W_B[j].matrix()).norm(), 1e-12) << "pose " << j;
}

test::SyntheticRigSpec rigSpec() {
  test::SyntheticRigSpec spec;  // 4 lidars, 20 keyframes, 360 deg with +-10 deg wobble, 150 planes
  spec.noise_m = 0.02;
  return spec;
}

TEST(RigBa, JointRecoversExtrinsicsFromFiveDegreesTwentyCentimetres) {
  const test::SyntheticRig rig = test::makeSyntheticRig(rigSpec());
  std::mt19937 rng(9);
  const RigState initial = test::perturbState(rig.truth, rng, 2.0, 0.1, 5.0, 0.2);
  RigState est;
  const LmResult r = solve(rig.features, 20, 4, {}, initial, &est, 15);
  EXPECT_TRUE(r.converged()) << r.briefReport();
  EXPECT_LE(r.iterations, 15);
  const Errors e = extrinsicErrors(est, rig.truth);
  EXPECT_LT(e.max_rot_deg, 0.05);
  EXPECT_LT(e.max_trans_m, 0.005);
}

TEST(RigBa, GaugeAndWorldFrameInvariance) {
  test::SyntheticRig rig = test::makeSyntheticRig(rigSpec());
  std::mt19937 rng(10);
  const RigState initial = test::perturbState(rig.truth, rng, 2.0, 0.1, 5.0, 0.2);
  RigState ref;
  solve(rig.features, 20, 4, {}, initial, &ref, 0, true);
  // World frame: left-multiply every pose by T0 (Theorem 3).
  const SE3 T0 = makeSE3(expSO3(Vec3(0.7, -2.0, 1.1)), Vec3(5.0, -3.0, 2.0));
  RigState moved = initial;
  for (auto& T : moved.T_W_B) T = T0 * T;
  RigState est;
  solve(rig.features, 20, 4, {}, moved, &est, 0, true);
  for (int k = 1; k < 4; ++k)
    EXPECT_LT(boxminus(est.T_B_L[k], ref.T_B_L[k]).norm(), 1e-9) << "lidar " << k << " line " << __LINE__;
  // Another gauge keyframe.
  RigProblemSettings s;
  s.gauge_keyframe = 7;
  solve(rig.features, 20, 4, s, initial, &est, 0, true);
  for (int k = 1; k < 4; ++k)
    EXPECT_LT(boxminus(est.T_B_L[k], ref.T_B_L[k]).norm(), 1e-9) << "lidar " << k << " line " << __LINE__;
}

TEST(RigBa, OutlierFeaturesKeepErrorWithinTwiceClean) {
  const test::SyntheticRigSpec spec = rigSpec();
  test::SyntheticRig rig = test::makeSyntheticRig(spec);
  std::mt19937 rng(11);
  const RigState initial = test::perturbState(rig.truth, rng, 2.0, 0.1, 5.0, 0.2);
  RigState clean;
  solve(rig.features, 20, 4, {}, initial, &clean);
  const Errors ec = extrinsicErrors(clean, rig.truth);
  // 10% outlier features: points scattered in a 0.5 m cube, seen by several lidars.
  std::uniform_real_distribution<double> u(-0.25, 0.25);
  const std::size_t n_out = rig.features.size() / 10;
  for (std::size_t i = 0; i < n_out; ++i) {
    const Vec3 centre(4.0 + i % 7, -3.0 + i % 5, 0.5 * (i % 3));
    Feature f;
    for (int j = 0; j < 20; j += 2) {
      for (int k = 0; k < 4; ++k) {
        ClusterObservation o{j, k, {}, {}};
        const SE3 G_inv = (rig.truth.T_W_B[j] * rig.truth.T_B_L[k]).inverse();
        for (int p = 0; p < 30; ++p) o.cluster.add(G_inv * (centre + Vec3(u(rng), u(rng), u(rng))));
        f.observations.push_back(o);
      }
    }
    rig.features.push_back(f);
  }
  RigState noisy;
  solve(rig.features, 20, 4, {}, initial, &noisy);
  const Errors en = extrinsicErrors(noisy, rig.truth);
  EXPECT_LT(en.max_rot_deg, std::max(2.0 * ec.max_rot_deg, 1e-4));
  EXPECT_LT(en.max_trans_m, std::max(2.0 * ec.max_trans_m, 1e-5));
}

TEST(RigBa, ExtrinsicsOnlyWithTruePoses) {
  const test::SyntheticRig rig = test::makeSyntheticRig(rigSpec());
  std::mt19937 rng(12);
  RigState initial = test::perturbState(rig.truth, rng, 0.0, 0.0, 5.0, 0.2);
  RigProblemSettings s;
  s.pose_free.assign(20, 0);
  RigState est;
  const LmResult r = solve(rig.features, 20, 4, s, initial, &est);
  EXPECT_TRUE(r.converged()) << r.briefReport();
  for (int j = 0; j < 20; ++j) EXPECT_EQ(est.T_W_B[j].matrix(), rig.truth.T_W_B[j].matrix());
  const Errors e = extrinsicErrors(est, rig.truth);
  EXPECT_LT(e.max_rot_deg, 0.05);
  EXPECT_LT(e.max_trans_m, 0.005);
}

TEST(RigBa, StaticSingleKeyframeWithOverlappingLidars) {
  test::SyntheticRigSpec spec = rigSpec();
  spec.keyframes = 1;
  spec.planes = 300;
  spec.observe_probability = 0.8;
  spec.points_per_cluster = 60;
  const test::SyntheticRig rig = test::makeSyntheticRig(spec);
  std::mt19937 rng(13);
  const RigState initial = test::perturbState(rig.truth, rng, 0.0, 0.0, 2.0, 0.05);
  RigState est;
  RigProblem problem(rig.features, 1, 4, {});
  EXPECT_EQ(problem.numParameters(), 18);  // only the three extrinsics: no pose is free
  const LmResult r = solve(rig.features, 1, 4, {}, initial, &est);
  EXPECT_TRUE(r.converged()) << r.briefReport();
  const Errors e = extrinsicErrors(est, rig.truth);
  EXPECT_LT(e.max_rot_deg, 0.05);
  EXPECT_LT(e.max_trans_m, 0.005);
}

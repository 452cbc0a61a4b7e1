// Chained J and H of the rig problem (eq. 54) against finite differences of the total cost, and the
// gradient-only linearisation against the full one.
#include <gtest/gtest.h>

#include "rigcal/core/rig.h"
#include "support/numeric_diff.h"
#include "support/synthetic_rig.h"

using namespace rigcal;

namespace {

void checkRigDerivatives(RigProblemSettings settings, unsigned seed) {
  test::SyntheticRigSpec spec;
  spec.keyframes = 6;
  spec.lidars = 3;
  spec.planes = 25;
  spec.points_per_cluster = 15;
  spec.yaw_sweep_deg = 300.0;  // rotations up to 180 deg between keyframes
  spec.turntable_radius_m = 3.0;
  spec.wobble_deg = 20.0;
  spec.seed = seed;
  const test::SyntheticRig rig = test::makeSyntheticRig(spec);
  std::mt19937 rng(seed + 100);
  const RigState state = test::perturbState(rig.truth, rng, 2.0, 0.1, 5.0, 0.2);
  settings.robust.kernel = RobustKernel::kNone;
  RigProblem problem(rig.features, spec.keyframes, spec.lidars, settings);
  const int n = problem.numParameters();
  ASSERT_GT(n, 0);
  double cost;
  Eigen::VectorXd J;
  Eigen::MatrixXd H;
  problem.linearize(state, &cost, &J, &H);
  const auto f = [&](const Eigen::VectorXd& dx) { return problem.cost(problem.plus(state, dx)); };
  EXPECT_NEAR(cost, f(Eigen::VectorXd::Zero(n)), 1e-10 * cost);
  const Eigen::VectorXd J_num = test::numericGradient(f, n);
  const Eigen::MatrixXd H_num = test::numericHessian(f, n, 1e-4);
  EXPECT_LT(test::relativeError(J, J_num), 1e-6);
  EXPECT_LT(test::relativeError(H, H_num), 1e-4);
  EXPECT_LT((H - H.transpose()).norm(), 1e-12 * H.norm());
  // Without H (the uncertainty's consider term asks for the gradient alone): the same cost and
  // gradient to the bit.
  double cost_alone;
  Eigen::VectorXd J_alone;
  problem.linearize(state, &cost_alone, &J_alone, nullptr);
  EXPECT_EQ(cost_alone, cost);
  ASSERT_EQ(J_alone.size(), J.size());
  EXPECT_TRUE(J_alone == J) << "largest difference " << (J_alone - J).cwiseAbs().maxCoeff();
}

}  // namespace

TEST(RigJacobianHessian, JointPosesAndExtrinsicsFiniteDiff) { checkRigDerivatives({}, 1); }

TEST(RigJacobianHessian, ExtrinsicsOnlyFiniteDiff) {
  RigProblemSettings s;
  s.pose_free.assign(6, 0);
  checkRigDerivatives(s, 2);
}

TEST(RigJacobianHessian, PosesOnlyFiniteDiff) {
  RigProblemSettings s;
  s.extrinsic_free.assign(3, 0);
  checkRigDerivatives(s, 3);
}

TEST(RigJacobianHessian, OtherGaugeKeyframeFiniteDiff) {
  RigProblemSettings s;
  s.gauge_keyframe = 3;
  checkRigDerivatives(s, 4);
}

// Hand-eye A X = X B: the closed form on exact synthetic motions, its robust
// refinement with outliers, and the degenerate single-axis case. The whole automatic initial
// guess on simulated sweeps is tests/slow/test_initial_guess_sim.cpp.
#include <gtest/gtest.h>

#include <iostream>

#include "rigcal/pipeline/initial_guess.h"

using namespace rigcal;

namespace {


SE3 randomPose(std::uint64_t& state, double max_angle, double max_t) {
  auto u = [&]() {  // splitmix64 -> [-1, 1)
    state += 0x9E3779B97F4A7C15ull;
    std::uint64_t z = state;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return 2.0 * static_cast<double>(z >> 11) / 9007199254740992.0 - 1.0;
  };
  const Vec3 axis = Vec3(u(), u(), u()).normalized();
  return makeSE3(expSO3(axis * max_angle * std::abs(u())), Vec3(u(), u(), u()) * max_t);
}

}  // namespace

TEST(HandEye, ClosedFormRecoversExactMotions) {
  std::uint64_t seed = 11;
  const SE3 X = makeSE3(rotationFromRpy(Vec3(0.3, -0.5, 1.9)), Vec3(0.4, -0.8, 0.3));
  std::vector<MotionPair> pairs;
  for (int i = 0; i < 20; ++i) {
    const SE3 A = randomPose(seed, 0.8, 1.5);
    pairs.push_back({A, X.inverse() * A * X});
  }
  const HandEyeResult r = solveHandEye(pairs);
  ASSERT_EQ(r.status, HandEyeStatus::kOk) << r.message;
  EXPECT_LT(rotationDistance(r.X, X), 1e-6);
  EXPECT_LT(translationDistance(r.X, X), 1e-6);
}

TEST(HandEye, RobustRefinementIgnoresOutlierPairs) {
  std::uint64_t seed = 5;
  const SE3 X = makeSE3(rotationFromRpy(Vec3(-0.2, 0.6, -1.2)), Vec3(-1.2, 0.1, 0.5));
  std::vector<MotionPair> pairs;
  for (int i = 0; i < 40; ++i) {
    const SE3 A = randomPose(seed, 0.6, 1.0);
    SE3 B = X.inverse() * A * X;
    B = randomPose(seed, 0.002, 0.005) * B;  // odometry noise: ~0.1 deg, ~5 mm
    if (i % 8 == 0) B = randomPose(seed, 0.3, 0.5) * B;  // 5 wrong pairs (failed odometry)
    pairs.push_back({A, B});
  }
  const HandEyeResult closed = solveHandEye(pairs);
  const HandEyeResult refined = refineHandEye(pairs, closed.X);
  ASSERT_EQ(refined.status, HandEyeStatus::kOk) << refined.message;
  std::cout << "closed form " << rotationDistance(closed.X, X) * 180 / M_PI << " deg / "
            << translationDistance(closed.X, X) * 1000 << " mm, refined " << rotationDistance(refined.X, X) * 180 / M_PI
            << " deg / " << translationDistance(refined.X, X) * 1000 << " mm\n";
  EXPECT_LT(rotationDistance(refined.X, X), rotationDistance(closed.X, X));
  EXPECT_LT(rotationDistance(refined.X, X) * 180 / M_PI, 0.2);
  EXPECT_LT(translationDistance(refined.X, X), 0.01);
}

TEST(HandEye, OneRotationAxisIsDegenerate) {
  const SE3 X = makeSE3(rotationFromRpy(Vec3(0.1, 0.2, 0.3)), Vec3(0.5, 0.2, 0.1));
  std::vector<MotionPair> pairs;
  for (int i = 1; i < 10; ++i) {
    const SE3 A = makeSE3(expSO3(Vec3(0, 0, 0.3 * i)), Vec3(0.1 * i, -0.05 * i, 0.0));
    pairs.push_back({A, X.inverse() * A * X});
  }
  EXPECT_EQ(solveHandEye(pairs).status, HandEyeStatus::kDegenerate);
}

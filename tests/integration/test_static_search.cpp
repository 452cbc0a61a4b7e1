// The static search (one keyframe) of the automatic initial guess on a synthetic scene: a room
// (floor, ceiling, four walls) with a ramp and two boxes that break its symmetry, seen by the base
// and by a second lidar whose true extrinsic is tens of degrees from the guess. The surface-normal
// rotation candidates must include the true rotation, and the whole search must recover X.
#include <gtest/gtest.h>

#include <cstdint>
#include <iostream>

#include "rigcal/pipeline/candidate_search.h"
#include "rigcal/pipeline/initial_guess.h"
#include "rigcal/pipeline/overlap_fit.h"

using namespace rigcal;

namespace {

constexpr double kDeg = M_PI / 180.0;

struct Rng {
  std::uint64_t state;
  double operator()() {  // splitmix64 -> [0, 1)
    state += 0x9E3779B97F4A7C15ull;
    std::uint64_t z = state;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) / 9007199254740992.0;
  }
};

// Points on the room's surfaces in the world (= base) frame, `n` per square metre-ish, 1 cm noise.
Eigen::Matrix3Xf scene(std::uint64_t seed, int n) {
  Rng u{seed};
  std::vector<Vec3> p;
  auto rect = [&](const Vec3& o, const Vec3& a, const Vec3& b, int count) {
    for (int i = 0; i < count; ++i) {
      const Vec3 noise(u() - 0.5, u() - 0.5, u() - 0.5);
      p.push_back(o + u() * a + u() * b + 0.02 * noise);
    }
  };
  const double X = 14.0, Y = 9.0, Z = 4.0;
  rect({-X, -Y, -1.5}, {2 * X, 0, 0}, {0, 2 * Y, 0}, 6 * n);      // floor
  rect({-X, -Y, Z - 1.5}, {2 * X, 0, 0}, {0, 2 * Y, 0}, 3 * n);   // ceiling
  rect({-X, -Y, -1.5}, {2 * X, 0, 0}, {0, 0, Z}, 2 * n);          // walls
  rect({-X, Y, -1.5}, {2 * X, 0, 0}, {0, 0, Z}, 2 * n);
  rect({-X, -Y, -1.5}, {0, 2 * Y, 0}, {0, 0, Z}, 2 * n);
  rect({X, -Y, -1.5}, {0, 2 * Y, 0}, {0, 0, Z}, 2 * n);
  rect({3, 2, -1.5}, {4, 1.5, 0}, {0, 0, 2.5}, n);                 // ramp-like slanted wall
  rect({-6, -4, -1.5}, {1.5, 0, 0}, {0, 0, 1.2}, n / 2);           // box faces
  rect({-6, -4, -1.5}, {0, 2.5, 0}, {0, 0, 1.2}, n / 2);
  rect({-6, -4, -0.3}, {1.5, 0, 0}, {0, 2.5, 0}, n / 2);
  rect({5, -6, -1.5}, {0.8, 0.8, 0}, {0, 0, 2.0}, n / 2);          // pillar, turned 45 deg
  rect({5, -6, -1.5}, {-0.8, 0.8, 0}, {0, 0, 2.0}, n / 2);
  Eigen::Matrix3Xf m(3, static_cast<Eigen::Index>(p.size()));
  for (std::size_t i = 0; i < p.size(); ++i) m.col(static_cast<Eigen::Index>(i)) = p[i].cast<float>();
  return m;
}

KeyframedCapture staticCapture(const SE3& X_true, const std::optional<SE3>& guess) {
  KeyframedCapture cap;
  cap.mode = CaptureMode::kStatic;
  cap.T_W_B = {SE3::Identity()};
  cap.keyframe_stamps_ns = {0};
  KeyframedLidar base, other;
  base.name = "base";
  other.name = "other";
  Scan sb, so;
  sb.points = scene(1, 4000);
  so.points = X_true.inverse().cast<float>() * scene(2, 3000);  // p_L = X^-1 p_B
  base.scans = {sb};
  other.scans = {so};
  base.keyframe = other.keyframe = {0};
  other.initial_extrinsic = guess;
  cap.lidars = {base, other};
  return cap;
}

const SE3 kTruth = makeSE3(expSO3(Vec3(0.3, -0.8, 1.9).normalized() * (70.0 * kDeg)), Vec3(0.4, -0.9, 0.3));

}  // namespace

TEST(StaticSearch, NormalCandidatesContainTheTrueRotation) {
  // The guess: 35 deg away about a tilted axis, the lever arm 0.3 m off.
  const SE3 guess = makeSE3(expSO3(Vec3(1, 1, 0).normalized() * (35.0 * kDeg)) * kTruth.linear(),
                            kTruth.translation() + Vec3(0.2, -0.2, 0.1));
  const KeyframedCapture cap = staticCapture(kTruth, guess);
  const InitialGuessSettings s;
  const BaseMap map = buildBaseMap(cap, s.base_map_voxel_m, s.overlap_icp.normal_neighbors);
  const std::vector<Mat3> rotations =
      staticNormalRotationCandidates(cap, 1, map, guess.linear(), s.static_search_radius_deg * kDeg, s);
  ASSERT_FALSE(rotations.empty());
  double closest = M_PI;
  for (const Mat3& R : rotations) closest = std::min(closest, Eigen::AngleAxisd(R.transpose() * kTruth.linear()).angle());
  std::cout << rotations.size() << " candidates, closest " << closest / kDeg << " deg from the truth\n";
  // The grid (5 deg) puts a rotation within 4.3 deg of any; the density's peak is that close.
  EXPECT_LT(closest / kDeg, 5.0);
}

TEST(StaticSearch, RecoversTheExtrinsicFromAGuessThirtyFiveDegreesOff) {
  const SE3 guess = makeSE3(expSO3(Vec3(1, 1, 0).normalized() * (35.0 * kDeg)) * kTruth.linear(),
                            kTruth.translation() + Vec3(0.2, -0.2, 0.1));
  const KeyframedCapture cap = staticCapture(kTruth, guess);
  const LidarInitialGuess g = estimateInitialExtrinsic(cap, 1, guess, InitialGuessSettings{});
  ASSERT_TRUE(g.ok) << g.message;
  const SE3 d = kTruth.inverse() * g.T_B_L;
  const double angle = Eigen::AngleAxisd(d.linear()).angle() / kDeg;
  std::cout << g.method << ": " << g.message << "; " << angle << " deg / " << d.translation().norm() * 1000 << " mm\n";
  EXPECT_LT(angle, 0.5);
  EXPECT_LT(d.translation().norm(), 0.05);
}

// The candidate searches run on the configured threads and pick in candidate order: the result
// is the same to the bit for any thread count.
TEST(StaticSearch, ResultDoesNotDependOnTheThreadCount) {
  const SE3 guess = makeSE3(expSO3(Vec3(1, 1, 0).normalized() * (35.0 * kDeg)) * kTruth.linear(),
                            kTruth.translation() + Vec3(0.2, -0.2, 0.1));
  const KeyframedCapture cap = staticCapture(kTruth, guess);
  const InitialGuessSettings s;
  const LidarInitialGuess one = estimateInitialExtrinsic(cap, 1, guess, s, {}, 1);
  ASSERT_TRUE(one.ok) << one.message;
  for (const int threads : {2, 3}) {
    const LidarInitialGuess many = estimateInitialExtrinsic(cap, 1, guess, s, {}, threads);
    ASSERT_TRUE(many.ok) << many.message;
    EXPECT_TRUE(many.T_B_L.matrix() == one.T_B_L.matrix()) << threads << " threads";
    EXPECT_EQ(many.score, one.score) << threads << " threads";
  }
}

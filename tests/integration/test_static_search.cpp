// The static search (one keyframe) of the automatic initial guess on a synthetic scene: a room
// (floor, ceiling, four walls) with a ramp and two boxes that break its symmetry, seen by the base
// and by a second lidar whose true extrinsic is tens of degrees from the guess. The surface-normal
// rotation candidates must include the true rotation, and the whole search must recover X.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>

#include "rigcal/pipeline/calibrate.h"
#include "rigcal/pipeline/candidate_search.h"
#include "rigcal/pipeline/icp.h"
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

// The guess of the tests: 35 deg away from `truth` about a tilted axis, the lever arm 0.3 m off.
SE3 guessOf(const SE3& truth) {
  return makeSE3(expSO3(Vec3(1, 1, 0).normalized() * (35.0 * kDeg)) * truth.linear(),
                 truth.translation() + Vec3(0.2, -0.2, 0.1));
}

}  // namespace

TEST(StaticSearch, NormalCandidatesContainTheTrueRotation) {
  const SE3 guess = guessOf(kTruth);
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
  const SE3 guess = guessOf(kTruth);
  const KeyframedCapture cap = staticCapture(kTruth, guess);
  const LidarInitialGuess g = estimateInitialExtrinsic(cap, 1, guess, InitialGuessSettings{});
  ASSERT_TRUE(g.ok) << g.message;
  const SE3 d = kTruth.inverse() * g.T_B_L;
  const double angle = Eigen::AngleAxisd(d.linear()).angle() / kDeg;
  std::cout << g.method << ": " << g.message << "; " << angle << " deg / " << d.translation().norm() * 1000 << " mm\n";
  EXPECT_LT(angle, 0.5);
  EXPECT_LT(d.translation().norm(), 0.05);
}

// The candidate scoring's successive halving runs each fit in instalments: 1 + 1 + 2 + 4 steps
// end exactly where one run of 8 does (same X to the bit, same share, rmse and inliers), from a
// start far enough off that every step moves X.
TEST(StaticSearch, AnOverlapFitInInstalmentsEndsWhereOneRunEnds) {
  const KeyframedCapture cap = staticCapture(kTruth, std::nullopt);
  const InitialGuessSettings s;
  const BaseMap map = buildBaseMap(cap, s.base_map_voxel_m, s.overlap_icp.normal_neighbors);
  const PlacedScans scans = placedScans(cap, 1, 1, 0.1, 20000);
  const SE3 start = makeSE3(expSO3(Vec3(0, 0, 1) * (3.0 * kDeg)) * kTruth.linear(), kTruth.translation() + Vec3(0.2, 0, 0));
  const OverlapResult once = overlapFit(scans.coarse, scans.poses, *map.coarse, start, 8, 1.0, 0.2, 0.1, 0.3);
  OverlapFit fit(scans.coarse, scans.poses, *map.coarse, start, 1.0, 0.2, 0.1, 0.3);
  for (const int steps : {1, 1, 2, 4}) fit.run(steps);
  const OverlapResult parts = fit.result();
  ASSERT_TRUE(once.ok);
  EXPECT_GT(rotationDistance(once.X, start), 1.0 * kDeg);
  EXPECT_TRUE(parts.X.matrix() == once.X.matrix());
  EXPECT_EQ(parts.share, once.share);
  EXPECT_EQ(parts.rmse_m, once.rmse_m);
  EXPECT_EQ(parts.inliers, once.inliers);
  EXPECT_EQ(parts.ok, once.ok);
  // Fewer steps end elsewhere: the instalments did take all 8.
  OverlapFit short_fit(scans.coarse, scans.poses, *map.coarse, start, 1.0, 0.2, 0.1, 0.3);
  short_fit.run(4);
  EXPECT_FALSE(short_fit.result().X.matrix() == once.X.matrix());
}

// The base map's coarse copy for the candidate scoring: the same surfaces at kCoarseScanVoxelM, no
// two points in one coarse voxel, a normal slot per point, and no coarser copy of its own.
TEST(StaticSearch, TheBaseMapsCoarseCopyIsTheMapAtTheCoarseVoxel) {
  const KeyframedCapture cap = staticCapture(kTruth, std::nullopt);
  const InitialGuessSettings s;
  const BaseMap map = buildBaseMap(cap, s.base_map_voxel_m, s.overlap_icp.normal_neighbors);
  ASSERT_TRUE(map.coarse);
  const BaseMap& c = *map.coarse;
  EXPECT_FALSE(c.coarse);
  ASSERT_TRUE(c.tree);
  EXPECT_EQ(c.normals.cols(), c.points.cols());
  EXPECT_LT(c.points.cols(), map.points.cols());
  EXPECT_EQ(voxelDownsample(c.points, kCoarseScanVoxelM).cols(), c.points.cols());
  // Every coarse point lies on the fine map's surfaces (within a coarse voxel's half diagonal).
  for (Eigen::Index i = 0; i < c.points.cols(); i += 7)
    EXPECT_GE(map.tree->nearest(c.points.col(i).cast<double>(), 0.5 * std::sqrt(3.0) * kCoarseScanVoxelM).index, 0);
}

// The candidate searches run on the configured threads and pick in candidate order: the result
// is the same to the bit for any thread count.
TEST(StaticSearch, ResultDoesNotDependOnTheThreadCount) {
  const SE3 guess = guessOf(kTruth);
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

// The guess times its parts, and calibrate() writes them under "initial extrinsics" as
// "initial extrinsics / <part>", which the run's total leaves out.
TEST(StaticSearch, TheGuessAndTheRunTimeItsParts) {
  const SE3 guess = guessOf(kTruth);
  const KeyframedCapture cap = staticCapture(kTruth, guess);
  const LidarInitialGuess g = estimateInitialExtrinsic(cap, 1, guess, InitialGuessSettings{});
  ASSERT_TRUE(g.ok) << g.message;
  std::vector<std::string> names;
  for (const StageTiming& t : g.timing) {
    names.push_back(t.name);
    EXPECT_GE(t.seconds, 0.0) << t.name;
  }
  EXPECT_EQ(names, (std::vector<std::string>{"base map", "rotation candidates", "candidate scoring"}));

  Capture capture;
  capture.mode = CaptureMode::kStatic;
  for (const KeyframedLidar& l : cap.lidars) {
    LidarRecording r;
    r.name = l.name;
    r.initial_extrinsic = l.initial_extrinsic;
    r.scans = l.scans;
    capture.lidars.push_back(r);
  }
  CalibrateSettings settings;
  const CalibrationRun run = calibrate(std::move(capture), settings);
  const std::vector<StageTiming>& rt = run.result.runtime;
  const auto stage = std::find_if(rt.begin(), rt.end(), [](const StageTiming& t) { return t.name == "initial extrinsics"; });
  ASSERT_NE(stage, rt.end());
  std::vector<std::string> parts;
  double parts_s = 0.0;
  for (auto it = stage + 1; it != rt.end() && it->isPart(); ++it) {
    parts.push_back(it->name);
    parts_s += it->seconds;
  }
  EXPECT_EQ(parts, (std::vector<std::string>{"initial extrinsics / base map", "initial extrinsics / rotation candidates",
                                             "initial extrinsics / candidate scoring"}));
  EXPECT_LE(parts_s, stage->seconds);
  double stages_s = 0.0;
  for (const StageTiming& t : rt)
    if (t.name.find(" / ") == std::string::npos) stages_s += t.seconds;
  EXPECT_DOUBLE_EQ(totalSeconds(rt), stages_s);
  EXPECT_LT(totalSeconds(rt), stages_s + parts_s);
}

// Two lidars to estimate run side by side on a share of the threads each, against one base map
// built once: each result equals its lidar's own estimate to the bit, for any thread count, and
// only the first one's timing carries the shared "base map".
TEST(StaticSearch, LidarsEstimatedSideBySideGiveEachOnesOwnResult) {
  const SE3 second_truth = makeSE3(expSO3(Vec3(-0.5, 0.2, 1.0).normalized() * (120.0 * kDeg)), Vec3(-0.6, 0.5, 0.2));
  KeyframedCapture cap = staticCapture(kTruth, guessOf(kTruth));
  KeyframedLidar third = cap.lidars[1];
  third.name = "third";
  third.scans[0].points = second_truth.inverse().cast<float>() * scene(3, 3000);
  third.initial_extrinsic = guessOf(second_truth);
  cap.lidars.push_back(third);
  const InitialGuessSettings s;
  std::vector<LidarInitialGuess> alone;
  for (const int k : {1, 2}) alone.push_back(estimateInitialExtrinsic(cap, k, cap.lidars[k].initial_extrinsic, s, {}, 1));
  for (const int threads : {1, 2, 3}) {
    std::vector<LidarInitialGuess> details;
    const std::vector<SE3> X = initialExtrinsics(cap, s, {}, &details, threads);
    ASSERT_EQ(X.size(), 3u);
    ASSERT_EQ(details.size(), 2u);
    EXPECT_TRUE(X[0].matrix() == SE3::Identity().matrix());
    for (std::size_t i = 0; i < 2; ++i) {
      EXPECT_TRUE(X[i + 1].matrix() == alone[i].T_B_L.matrix()) << threads << " threads, lidar " << i + 1;
      EXPECT_EQ(details[i].score, alone[i].score) << threads << " threads, lidar " << i + 1;
      ASSERT_FALSE(details[i].timing.empty());
      EXPECT_EQ(details[i].timing.front().name == "base map", i == 0) << threads << " threads, lidar " << i + 1;
    }
  }
  for (const auto& [g, truth] : {std::pair{alone[0], kTruth}, std::pair{alone[1], second_truth}}) {
    ASSERT_TRUE(g.ok) << g.message;
    EXPECT_LT(Eigen::AngleAxisd((truth.inverse() * g.T_B_L).linear()).angle() / kDeg, 0.5) << g.name;
  }
}

namespace {

// normalRotationCandidates' score written out in full, as docs/initial-guess.md step 5 states it:
// the share of the lidar's normals (every stride-th valid one of its keyframe) that fall, turned
// into the world, on a latitude-longitude cell of the base map's normals (either sign, dilated by
// one cell), for every rotation of the grid; the best first (grid order on ties), then the best
// separated ones. The search itself stops counting a rotation early; this counts every normal.
std::vector<Mat3> everyRotationScored(const KeyframedCapture& cap, const BaseMap& map, const InitialGuessSettings& s) {
  const double cell = s.normal_search_cell_deg * kDeg;
  const int rows = static_cast<int>(std::ceil(M_PI / cell)), cols = static_cast<int>(std::ceil(2.0 * M_PI / cell));
  const auto cellOf = [&](const Vec3& n) {
    const int r = std::clamp(static_cast<int>(std::acos(std::clamp(n.z(), -1.0, 1.0)) / cell), 0, rows - 1);
    const int c = std::clamp(static_cast<int>((std::atan2(n.y(), n.x()) + M_PI) / cell), 0, cols - 1);
    return r * cols + c;
  };
  std::vector<char> hit(static_cast<std::size_t>(rows * cols), 0), occupied(hit.size(), 0);
  for (Eigen::Index i = 0; i < map.normals.cols(); ++i)
    if (map.normals.col(i).squaredNorm() >= kMinNormalSquaredNorm)
      hit[cellOf(map.normals.col(i))] = hit[cellOf(-map.normals.col(i))] = 1;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      if (hit[r * cols + c])
        for (int dr = -1; dr <= 1; ++dr)
          for (int dc = -1; dc <= 1; ++dc) occupied[std::clamp(r + dr, 0, rows - 1) * cols + (c + dc + cols) % cols] = 1;

  const Eigen::Matrix3Xf pts = voxelDownsample(cap.lidars[1].scans[0].points, kNormalSearchVoxelM);
  const NearestNeighbors tree(pts);
  const Eigen::Matrix3Xd n = planarNormals(pts, tree, kNormalSearchNeighbors);
  const Eigen::Index stride = std::max<Eigen::Index>(1, n.cols() / kNormalSearchNormalsPerScan);
  std::vector<Vec3> local;
  for (Eigen::Index c = 0; c < n.cols(); c += stride)
    if (n.col(c).squaredNorm() >= kMinNormalSquaredNorm) local.push_back(n.col(c));

  std::vector<std::pair<double, Mat3>> scored;
  const double step = s.normal_search_step_deg * kDeg;
  const int m = static_cast<int>(std::floor(M_PI / step));
  for (int a = -m; a <= m; ++a)
    for (int b = -m; b <= m; ++b)
      for (int c = -m; c <= m; ++c) {
        const Vec3 v = Vec3(a, b, c) * step;
        if (v.norm() > M_PI + 1e-9) continue;
        const Mat3 R = expSO3(v);
        int hits = 0;
        for (const Vec3& w : local) hits += occupied[cellOf(cap.T_W_B[0].linear() * R * w)];
        scored.push_back({static_cast<double>(hits) / static_cast<double>(local.size()), R});
      }
  std::stable_sort(scored.begin(), scored.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
  std::vector<Mat3> best;
  for (const auto& [score, R] : scored) {
    if (static_cast<int>(best.size()) >= s.normal_search_candidates) break;
    bool far = true;
    for (const Mat3& B : best)
      far = far && Eigen::AngleAxisd(B.transpose() * R).angle() >= s.normal_search_separation_deg * kDeg;
    if (far) best.push_back(R);
  }
  return best;
}

}  // namespace

// The surface-normal search over SO(3) stops counting a rotation once it has missed more often than
// the picks allow; it picks exactly what scoring every rotation in full picks, in the same order,
// with the base map's directions coarse (3 deg cells, the default: few misses) and fine (1 deg: a
// sparse direction set, many rounds of the miss allowance), on 1 and 2 threads.
TEST(StaticSearch, TheSurfaceNormalSearchPicksWhatScoringEveryRotationInFullPicks) {
  const KeyframedCapture cap = staticCapture(kTruth, std::nullopt);
  for (const double cell_deg : {3.0, 1.0}) {
    InitialGuessSettings s;
    s.normal_search_cell_deg = cell_deg;
    const BaseMap map = buildBaseMap(cap, s.base_map_voxel_m, s.overlap_icp.normal_neighbors);
    const std::vector<Mat3> expected = everyRotationScored(cap, map, s);
    ASSERT_EQ(static_cast<int>(expected.size()), s.normal_search_candidates);
    for (const int threads : {1, 2}) {
      const std::vector<Mat3> picks = normalRotationCandidates(cap, 1, map, s, threads);
      ASSERT_EQ(picks.size(), expected.size()) << cell_deg << " deg, " << threads << " threads";
      for (std::size_t i = 0; i < picks.size(); ++i)
        EXPECT_TRUE(picks[i] == expected[i]) << "pick " << i << ", " << cell_deg << " deg, " << threads << " threads";
    }
  }
}

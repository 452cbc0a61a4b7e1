// Keyframe selection, scan assignment with SE(3)-interpolated base poses, and deskew, on
// trajectories with a known closed form (constant twist: T(t) = T0 Exp(t xi)).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "rigcal/pipeline/capture.h"
#include "rigcal/pipeline/deskew.h"
#include "rigcal/pipeline/keyframes.h"

using namespace rigcal;

namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr std::int64_t kMs = 1'000'000;

// T_W_B(t) = T0 Exp(t xi), t in seconds.
struct Motion {
  SE3 T0 = makeSE3(expSO3(Vec3(0.1, -0.2, 0.3)), Vec3(1.0, 2.0, 0.5));
  Vec6 xi = (Vec6() << 0.2, -0.1, 1.5, 1.0, 0.3, 0.05).finished();  // rad/s, m/s
  SE3 at(double t) const { return T0 * expSE3(t * xi); }
};

PoseTrack trackOf(const Motion& m, int n, std::int64_t step_ns) {
  std::vector<std::int64_t> stamps;
  std::vector<SE3> poses;
  for (int i = 0; i < n; ++i) {
    stamps.push_back(i * step_ns);
    poses.push_back(m.at(double(i * step_ns) * 1e-9));
  }
  return PoseTrack(stamps, poses);
}

}  // namespace

TEST(PoseTrack, InterpolatesOnTheGeodesicAndBoundsExtrapolation) {
  const Motion m;
  const PoseTrack track = trackOf(m, 11, 100 * kMs);
  ASSERT_FALSE(track.empty());
  for (std::int64_t t : {std::int64_t(0), 37 * kMs, 100 * kMs, 555 * kMs, 1000 * kMs}) {
    const auto T = track.at(t);
    ASSERT_TRUE(T) << t;
    EXPECT_LT(rotationDistance(*T, m.at(double(t) * 1e-9)), 1e-12) << t;
    EXPECT_LT(translationDistance(*T, m.at(double(t) * 1e-9)), 1e-12) << t;
  }
  EXPECT_FALSE(track.at(-1));
  EXPECT_FALSE(track.at(1000 * kMs + 1));
  const auto ext = track.at(1050 * kMs, 50 * kMs);
  ASSERT_TRUE(ext);
  EXPECT_LT(translationDistance(*ext, m.at(1.05)), 1e-12);
  EXPECT_TRUE(PoseTrack({0, 0}, {SE3::Identity(), SE3::Identity()}).empty());  // stamps must increase
  EXPECT_TRUE(PoseTrack({0}, {}).empty());
}

TEST(Keyframes, SweepEveryAngleOrDistance) {
  KeyframeSettings s;
  s.angle_deg = 10.0;
  s.distance_m = 100.0;
  std::vector<std::int64_t> stamps;
  std::vector<SE3> poses;
  for (int i = 0; i < 100; ++i) {  // 1.5 deg per scan about z
    stamps.push_back(i * 100 * kMs);
    poses.push_back(makeSE3(expSO3(Vec3(0, 0, 1.5 * i * kDeg)), Vec3::Zero()));
  }
  const auto kf = selectKeyframes(stamps, poses, s);
  ASSERT_GE(kf.size(), 2u);
  EXPECT_EQ(kf[0].base_scan, 0u);
  for (std::size_t k = 1; k < kf.size(); ++k) {
    // Each keyframe is the first scan at or past 10 deg from the previous keyframe.
    EXPECT_GE(rotationDistance(kf[k - 1].T_W_B, kf[k].T_W_B), 10.0 * kDeg - 1e-12);
    EXPECT_LT(rotationDistance(kf[k - 1].T_W_B, poses[kf[k].base_scan - 1]), 10.0 * kDeg);
    EXPECT_EQ(kf[k].stamp_ns, stamps[kf[k].base_scan]);
  }
  // 148.5 deg in total: keyframes at 0, 10.5, 21, ... (every 7 scans).
  EXPECT_EQ(kf.size(), 15u);

  // Travel only: 0.12 m per scan, distance 0.5 m -> every 5th scan.
  s.distance_m = 0.5;
  for (int i = 0; i < 100; ++i) poses[i] = makeSE3(Mat3::Identity(), Vec3(0.12 * i, 0, 0));
  const auto kt = selectKeyframes(stamps, poses, s);
  for (std::size_t k = 1; k < kt.size(); ++k) EXPECT_EQ(kt[k].base_scan - kt[k - 1].base_scan, 5u);
}

TEST(Keyframes, StopAndGoOnePerStop) {
  KeyframeSettings s;
  s.stop_and_go = true;
  std::vector<std::int64_t> stamps;
  std::vector<SE3> poses;
  std::vector<std::size_t> middles;
  std::mt19937 rng(4);
  std::normal_distribution<double> jitter(0.0, 1e-4);  // odometry noise while still
  int i = 0;
  for (int stop = 0; stop < 5; ++stop) {
    const SE3 at_stop = makeSE3(expSO3(Vec3(0, 0, 30.0 * stop * kDeg)), Vec3(0.3 * stop, 0, 0));
    middles.push_back(std::size_t(i + 2));
    for (int k = 0; k < 5; ++k, ++i) {
      stamps.push_back(i * 100 * kMs);
      poses.push_back(boxplus(at_stop, (Vec6() << jitter(rng), jitter(rng), jitter(rng), jitter(rng), jitter(rng),
                                        jitter(rng)).finished()));
    }
    if (stop < 4)
      for (int k = 1; k <= 2; ++k, ++i) {  // moving between stops
        stamps.push_back(i * 100 * kMs);
        poses.push_back(makeSE3(expSO3(Vec3(0, 0, (30.0 * stop + 10.0 * k) * kDeg)), Vec3(0.3 * stop + 0.1 * k, 0, 0)));
      }
  }
  const auto kf = selectKeyframes(stamps, poses, s);
  ASSERT_EQ(kf.size(), 5u);
  for (std::size_t k = 0; k < 5; ++k) EXPECT_EQ(kf[k].base_scan, middles[k]);
  // One scan per stop (no still pairs): every scan is a stop.
  std::vector<std::int64_t> st2;
  std::vector<SE3> po2;
  for (std::size_t k = 0; k < 5; ++k) {
    st2.push_back(stamps[middles[k]]);
    po2.push_back(poses[middles[k]]);
  }
  EXPECT_EQ(selectKeyframes(st2, po2, s).size(), 5u);
}

TEST(Keyframes, AssignScansByOwnStampWithInterpolatedBasePose) {
  const Motion m;
  const PoseTrack track = trackOf(m, 21, 100 * kMs);
  KeyframeSettings s;
  s.angle_deg = 20.0;
  const auto kf = selectKeyframes(track.stamps(), track.poses(), s);
  ASSERT_GE(kf.size(), 3u);
  // Another lidar, not synchronised: 37 ms after each base scan, and one far off the track.
  std::vector<std::int64_t> other;
  for (int i = 0; i < 20; ++i) other.push_back(i * 100 * kMs + 37 * kMs);
  other.push_back(5000 * kMs);
  const AssignmentResult a = assignScans(kf, track, other, 1000 * kMs);
  ASSERT_EQ(a.unassigned.size(), 1u);
  EXPECT_EQ(a.unassigned[0], 20u);
  ASSERT_EQ(a.assigned.size(), 20u);
  for (const ScanAssignment& s_a : a.assigned) {
    const double t = double(other[s_a.scan]) * 1e-9;
    EXPECT_LT(rotationDistance(s_a.T_W_B, m.at(t)), 1e-12);
    EXPECT_LT(translationDistance(s_a.T_W_B, m.at(t)), 1e-12);
    // Nearest keyframe in time.
    for (const Keyframe& k : kf) EXPECT_LE(std::llabs(s_a.dt_ns), std::llabs(other[s_a.scan] - k.stamp_ns));
    const SE3 recomposed = kf[s_a.keyframe].T_W_B * s_a.T_Bk_B;
    EXPECT_LT(translationDistance(recomposed, s_a.T_W_B), 1e-12);
  }
  // A tight window leaves scans unassigned instead of joining them far from their keyframe.
  EXPECT_GT(assignScans(kf, track, other, 50 * kMs).unassigned.size(), 1u);
}

// A static capture (one synchronised frame per lidar, as OpenCalib's scenes): every lidar's frame
// joins the one keyframe, with its points as read.
TEST(Keyframes, StaticCaptureKeepsEveryLidarsFrame) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-5.0f, 5.0f);
  Capture capture;
  capture.mode = CaptureMode::kStatic;
  for (const char* name : {"top", "left", "right"}) {
    LidarRecording l;
    l.name = name;
    l.initial_extrinsic = SE3::Identity();
    Scan scan;
    scan.stamp_ns = 1'000'000'000;
    scan.points = Eigen::Matrix3Xf::NullaryExpr(3, 500, [&] { return u(rng); });
    l.scans.push_back(scan);
    capture.lidars.push_back(l);
  }
  const Capture read = capture;
  const CalibrateSettings settings;
  const KeyframedCapture k = keyframeCapture(std::move(capture), settings);
  ASSERT_EQ(k.keyframe_stamps_ns.size(), 1u);
  ASSERT_EQ(k.lidars.size(), 3u);
  for (std::size_t i = 0; i < k.lidars.size(); ++i) {
    ASSERT_EQ(k.lidars[i].scans.size(), 1u) << read.lidars[i].name;
    EXPECT_EQ(k.lidars[i].keyframe.front(), 0);
    EXPECT_TRUE(k.lidars[i].scans.front().points == read.lidars[i].scans.front().points) << read.lidars[i].name;
  }
}

TEST(Deskew, MovesEveryPointToTheReferencePose) {
  const Motion m;
  const PoseTrack track = trackOf(m, 6, 50 * kMs);
  const SE3 T_B_L = makeSE3(rotationFromRpy(Vec3(0.1, 0.6, -1.2)), Vec3(0.4, -0.3, 0.2));
  // World points on two planes, each observed at its own time within a 100 ms sweep.
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  Scan scan;
  scan.stamp_ns = 100 * kMs;
  const int n = 2000;
  scan.points.resize(3, n);
  std::vector<Vec3> world(n);
  for (int i = 0; i < n; ++i) {
    world[i] = i % 2 ? Vec3(u(rng), u(rng), -2.0) : Vec3(8.0, u(rng), u(rng));
    const float t_rel = float(i) / float(n) * 0.1f;
    scan.time_s.push_back(t_rel);
    scan.intensity.push_back(float(i));
    const double tau = 0.1 + double(t_rel);
    scan.points.col(i) = ((m.at(tau) * T_B_L).inverse() * world[i]).cast<float>();
  }
  const std::int64_t t_ref = 150 * kMs;
  const DeskewResult r = deskew(scan, track, T_B_L, t_ref);
  ASSERT_TRUE(r.applied);
  ASSERT_EQ(r.scan.size(), std::size_t(n));
  EXPECT_EQ(r.scan.stamp_ns, t_ref);
  EXPECT_FALSE(r.scan.hasTime());
  const SE3 T_Lref_W = (m.at(0.15) * T_B_L).inverse();
  double err = 0.0, raw = 0.0;
  for (int i = 0; i < n; ++i) {
    const Vec3 truth = T_Lref_W * world[i];
    err = std::max(err, (r.scan.points.col(i).cast<double>() - truth).norm());
    raw = std::max(raw, (scan.points.col(i).cast<double>() - truth).norm());
  }
  std::printf("deskew: max point error %.2e m deskewed, %.3f m raw (largest shift %.3f m)\n", err, raw, r.max_shift_m);
  EXPECT_LT(err, 1e-5);  // float storage of ~10 m coordinates
  EXPECT_GT(raw, 0.1);
  EXPECT_EQ(r.scan.intensity, scan.intensity);

  // Off the track: points whose time has no base pose are dropped and counted.
  Scan late = scan;
  late.stamp_ns = 200 * kMs;  // times 200..300 ms, track ends at 250 ms
  const DeskewResult d = deskew(late, track, T_B_L, t_ref);
  EXPECT_GT(d.dropped, 0u);
  EXPECT_EQ(d.dropped + d.scan.size(), std::size_t(n));
  // A scan without per-point time is left as it is.
  Scan no_time = scan;
  no_time.time_s.clear();
  EXPECT_FALSE(deskew(no_time, track, T_B_L, t_ref).applied);
}

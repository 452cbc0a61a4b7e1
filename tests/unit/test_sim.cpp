// The simulator: rays hit the surfaces they report, beam patterns follow the models, the truth
// maps points onto their planes, noise has the stated level, and runs are deterministic.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "rigcal/sim/simulator.h"

using namespace rigcal;
using namespace rigcal::sim;

namespace {
constexpr double kDeg = M_PI / 180.0;

SimulationSettings smallSettings(const std::string& rig, SceneKind scene, int stops) {
  SimulationSettings s;
  s.rig = builtinRig(rig);
  s.scene.kind = scene;
  s.sweep.stops = stops;
  s.sweep.wobble_deg = 2.0;
  s.seed = 11;
  return s;
}

// Signed distance of a lidar point to its labelled plane, through the true pose at time t.
double planeDistance(const SimulationResult& r, const SimulatedLidar& l, const Scan& scan,
                     std::size_t i, bool per_point_time) {
  const std::int64_t stamp =
      scan.stamp_ns + (per_point_time ? std::llround(1e9 * scan.time_s[i]) : 0);
  const Vec3 p_W = r.T_W_B(stamp) * l.T_B_L * scan.points.col(static_cast<Eigen::Index>(i)).cast<double>();
  const ScenePlane* plane = r.plane(scan.label[i]);
  EXPECT_NE(plane, nullptr);
  return plane->normal.dot(p_W) - plane->offset;
}
}  // namespace

TEST(Sim, NoiseFreePointsLieOnTheirLabelledPlanes) {
  SimulationSettings s = smallSettings("car-roof-4", SceneKind::kRoom, 4);
  s.noise.scale = 0.0;
  const SimulationResult r = simulate(s);
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_EQ(r.lidars.size(), 4u);
  EXPECT_EQ(r.lidars[0].name, "top");
  std::size_t n = 0;
  std::set<int> ids;
  for (const SimulatedLidar& l : r.lidars) {
    ASSERT_EQ(l.scans.size(), 4u);
    for (const Scan& scan : l.scans) {
      ASSERT_EQ(scan.label.size(), scan.size());
      ASSERT_EQ(scan.time_s.size(), scan.size());
      for (std::size_t i = 0; i < scan.size(); ++i) {
        // float storage of points at up to ~25 m: a few micrometres.
        ASSERT_LT(std::abs(planeDistance(r, l, scan, i, false)), 2e-5) << l.name << " point " << i;
        EXPECT_EQ(scan.time_s[i], 0.0f);
        ids.insert(scan.label[i]);
        ++n;
      }
    }
  }
  EXPECT_GT(n, 100000u);
  EXPECT_GT(ids.size(), 20u);  // walls, floor, ceiling, pillar and box faces
}

TEST(Sim, NoiseHasTheStatedLevel) {
  const SimulationSettings s = smallSettings("car-roof-4", SceneKind::kRoom, 3);
  const SimulationResult r = simulate(s);
  ASSERT_TRUE(r.ok) << r.message;
  for (const SimulatedLidar& l : r.lidars) {
    const double sr = l.range_sigma_m, sa = l.angle_sigma_deg * kDeg;
    double sum_sq = 0.0, sum_expected = 0.0;
    for (const Scan& scan : l.scans) {
      for (std::size_t i = 0; i < scan.size(); ++i) {
        const double d = planeDistance(r, l, scan, i, false);
        const Vec3 p_L = scan.points.col(static_cast<Eigen::Index>(i)).cast<double>();
        const Vec3 n_L = (r.T_W_B(scan.stamp_ns) * l.T_B_L).linear().transpose() *
                         r.plane(scan.label[i])->normal;
        const double c = n_L.dot(p_L.normalized());
        // Sigma_p = sr^2 u u^T + (r sa)^2 (I - u u^T), seen along the plane normal.
        const double var = sr * sr * c * c + std::pow(p_L.norm() * sa, 2) * (1.0 - c * c);
        ASSERT_LT(std::abs(d), 6.0 * std::sqrt(sr * sr + std::pow(p_L.norm() * sa, 2)) + 1e-4);
        sum_sq += d * d;
        sum_expected += var;
      }
    }
    EXPECT_NEAR(sum_sq / sum_expected, 1.0, 0.05) << l.name;
  }
}

TEST(Sim, SpinningBeamsFollowTheVerticalAngles) {
  SimulationSettings s = smallSettings("car-roof-4", SceneKind::kRoom, 1);
  s.noise.scale = 0.0;
  const SimulationResult r = simulate(s);
  ASSERT_TRUE(r.ok) << r.message;
  for (const char* name : {"top", "left", "right"}) {
    const SimulatedLidar* l = r.lidar(name);
    ASSERT_NE(l, nullptr);
    const std::vector<double>& angles = l->model.vertical_angles_deg;
    std::vector<int> per_channel(angles.size(), 0);
    const Scan& scan = l->scans[0];
    for (std::size_t i = 0; i < scan.size(); ++i) {
      const Vec3 p = scan.points.col(static_cast<Eigen::Index>(i)).cast<double>();
      const double el = std::asin(p.z() / p.norm()) / kDeg;
      std::size_t best = 0;
      for (std::size_t c = 1; c < angles.size(); ++c) {
        if (std::abs(angles[c] - el) < std::abs(angles[best] - el)) best = c;
      }
      ASSERT_LT(std::abs(angles[best] - el), 1e-3) << name;
      ++per_channel[best];
    }
    const int n_az = static_cast<int>(std::lround(360.0 / l->model.azimuth_resolution_deg));
    for (int count : per_channel) {
      EXPECT_GT(count, n_az / 2) << name;  // a closed room returns most rays of every channel
      EXPECT_LE(count, n_az) << name;
    }
  }
}

TEST(Sim, RosetteBeamsStayInsideTheFieldOfView) {
  SimulationSettings s = smallSettings("mid100-avia", SceneKind::kRoom, 2);
  s.noise.scale = 0.0;
  const SimulationResult r = simulate(s);
  ASSERT_TRUE(r.ok) << r.message;
  for (const SimulatedLidar& l : r.lidars) {
    ASSERT_EQ(l.model.kind, LidarKind::kRosette);
    double max_off = 0.0, max_h = 0.0, max_v = 0.0;
    for (const Scan& scan : l.scans) {
      for (std::size_t i = 0; i < scan.size(); ++i) {
        const Vec3 d = scan.points.col(static_cast<Eigen::Index>(i)).cast<double>().normalized();
        max_off = std::max(max_off, std::acos(std::min(1.0, d.x())) / kDeg);
        max_h = std::max(max_h, std::abs(std::atan2(d.y(), d.x())) / kDeg);
        max_v = std::max(max_v, std::abs(std::asin(d.z())) / kDeg);
      }
    }
    if (l.model.fov_shape == FovShape::kCircular) {
      EXPECT_LE(max_off, 0.5 * l.model.fov_h_deg + 1e-3) << l.name;
      EXPECT_GT(max_off, 0.49 * l.model.fov_h_deg) << l.name;  // the pattern fills the field
    } else {
      EXPECT_LE(max_h, 0.5 * l.model.fov_h_deg + 1e-3) << l.name;
      EXPECT_LE(max_v, 0.5 * l.model.fov_v_deg + 1e-3) << l.name;
      EXPECT_GT(max_h, 0.49 * l.model.fov_h_deg) << l.name;
      EXPECT_GT(max_v, 0.49 * l.model.fov_v_deg) << l.name;
    }
  }
}

TEST(Sim, RosetteDoesNotRepeat) {
  const LidarModel m = mid40Lidar();
  const std::vector<Beam> a = scanBeams(m, 0.0), b = scanBeams(m, m.scan_period_s);
  ASSERT_EQ(a.size(), b.size());
  // The next scan traces a different path: most rays point elsewhere than the same ray before.
  std::size_t moved = 0;
  for (std::size_t i = 0; i < a.size(); ++i) moved += (a[i].dir_L - b[i].dir_L).norm() > 1e-3 ? 1 : 0;
  EXPECT_GT(moved, a.size() * 9 / 10);
}

TEST(Sim, FirstKeyframeIsTheWorldAndStopsFollowTheTurntable) {
  const SimulationSettings s = smallSettings("car-roof-4", SceneKind::kRoom, 6);
  const SimulationResult r = simulate(s);
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_EQ(r.keyframe_stamps_ns.size(), 6u);
  EXPECT_TRUE(r.T_W_B(r.keyframe_stamps_ns[0]).isApprox(SE3::Identity(), 1e-12));
  EXPECT_EQ(r.poses.front().stamp_ns, r.keyframe_stamps_ns[0]);
  for (std::size_t j = 1; j < 6; ++j) {
    const SE3 T = r.T_W_B(r.keyframe_stamps_ns[j]);
    // The yaw advances 60 deg per stop; the wobble adds at most 2 deg of roll/pitch each side.
    EXPECT_NEAR(rotationDistance(T, SE3::Identity()) / kDeg, 60.0 * static_cast<double>(std::min(j, 6 - j)), 4.5);
    // The axis is offset from the base lidar, so the base lidar moves.
    EXPECT_GT(T.translation().norm(), 0.3);
  }
  // Lidars are not synchronised: each scans at the stop time plus its own offset.
  for (const SimulatedLidar& l : r.lidars) {
    for (std::size_t j = 0; j < 6; ++j) {
      EXPECT_EQ(l.scans[j].stamp_ns - r.keyframe_stamps_ns[j], std::llround(l.clock_offset_s * 1e9));
    }
  }
  EXPECT_GT(r.lidar("rear")->clock_offset_s, 0.0);
}

TEST(Sim, ContinuousSweepIsMotionDistortedAndPointTimesUndoIt) {
  SimulationSettings s = smallSettings("car-roof-4", SceneKind::kRoom, 0);
  s.sweep.mode = SweepMode::kContinuous;
  s.sweep.rate_deg_s = 60.0;
  s.sweep.sweep_angle_deg = 30.0;
  s.noise.scale = 0.0;
  const SimulationResult r = simulate(s);
  ASSERT_TRUE(r.ok) << r.message;
  const SimulatedLidar& top = r.lidars[0];
  EXPECT_EQ(top.scans.size(), 5u);
  double max_with_time = 0.0, max_without = 0.0;
  for (const SimulatedLidar& l : r.lidars) {
    const Scan& scan = l.scans[1];
    for (std::size_t i = 0; i < scan.size(); ++i) {
      max_with_time = std::max(max_with_time, std::abs(planeDistance(r, l, scan, i, true)));
      max_without = std::max(max_without, std::abs(planeDistance(r, l, scan, i, false)));
    }
    EXPECT_GT(scan.time_s.back(), 0.09f);
  }
  EXPECT_LT(max_with_time, 5e-5);
  EXPECT_GT(max_without, 0.1);  // 6 deg of turn per scan at several metres
}

TEST(Sim, VehicleLoopDrivesACircle) {
  SimulationSettings s = smallSettings("car-roof-4", SceneKind::kOutdoor, 0);
  s.sweep.mode = SweepMode::kVehicleLoop;
  s.sweep.sweep_angle_deg = 90.0;
  s.noise.scale = 0.0;
  const SimulationResult r = simulate(s);
  ASSERT_TRUE(r.ok) << r.message;
  const SE3 T_end = r.T_W_B(r.poses.back().stamp_ns);
  // A quarter circle of radius 4 m: the chord is 4 sqrt(2) m, the heading turned 90 deg.
  EXPECT_NEAR(T_end.translation().head<2>().norm(), 4.0 * std::sqrt(2.0), 0.15);
  EXPECT_NEAR(rotationDistance(T_end, SE3::Identity()) / kDeg, 90.0, 4.0);
  for (const SimulatedLidar& l : r.lidars) {
    const Scan& scan = l.scans[2];
    for (std::size_t i = 0; i < scan.size(); i += 7) {
      ASSERT_LT(std::abs(planeDistance(r, l, scan, i, true)), 1e-4) << l.name;
    }
  }
}

TEST(Sim, SameSeedSameOutputAnyThreadCount) {
  SimulationSettings s = smallSettings("car-roof-4", SceneKind::kRoom, 2);
  const SimulationResult a = simulate(s);
  s.num_threads = 3;
  const SimulationResult b = simulate(s);
  s.seed = 12;
  const SimulationResult c = simulate(s);
  ASSERT_TRUE(a.ok && b.ok && c.ok);
  bool any_difference = false;
  for (std::size_t k = 0; k < a.lidars.size(); ++k) {
    for (std::size_t j = 0; j < a.lidars[k].scans.size(); ++j) {
      const Scan &sa = a.lidars[k].scans[j], &sb = b.lidars[k].scans[j], &sc = c.lidars[k].scans[j];
      ASSERT_EQ(sa.size(), sb.size());
      EXPECT_TRUE(sa.points == sb.points);
      EXPECT_EQ(sa.label, sb.label);
      EXPECT_EQ(sa.intensity, sb.intensity);
      if (sa.size() != sc.size() || !(sa.points == sc.points)) any_difference = true;
    }
  }
  EXPECT_TRUE(any_difference);
}

TEST(Sim, DegenerateScenesHaveOnlyTheirSurfaces) {
  for (SceneKind kind : {SceneKind::kCorridor, SceneKind::kField}) {
    SimulationSettings s = smallSettings("car-roof-4", kind, 2);
    const SimulationResult r = simulate(s);
    ASSERT_TRUE(r.ok) << r.message;
    EXPECT_EQ(r.planes.size(), kind == SceneKind::kField ? 1u : 3u);
    std::set<int> ids;
    for (const SimulatedLidar& l : r.lidars) {
      for (const Scan& scan : l.scans) ids.insert(scan.label.begin(), scan.label.end());
    }
    EXPECT_EQ(ids.size(), r.planes.size()) << sceneKindName(kind);
  }
}

TEST(Sim, PerturbedExtrinsicHasExactlyTheRequestedError) {
  const SE3 T = builtinRig("car-roof-4").lidars[1].T_B_L;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const SE3 P = perturbExtrinsic(T, 3.0, 0.1, seed);
    EXPECT_NEAR(rotationDistance(P, T) / kDeg, 3.0, 1e-9);
    EXPECT_NEAR(translationDistance(P, T), 0.1, 1e-12);
  }
  EXPECT_FALSE(perturbExtrinsic(T, 3.0, 0.1, 1).isApprox(perturbExtrinsic(T, 3.0, 0.1, 2)));
}

TEST(Sim, BadSettingsAreReportedNotThrown) {
  SimulationSettings s;
  EXPECT_FALSE(simulate(s).ok);  // no rig
  s.rig = builtinRig("car-roof-4");
  s.rig.base_lidar = "nope";
  const SimulationResult r = simulate(s);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("nope"), std::string::npos);
}

// Deskew on a noisy continuous simulated sweep: the turntable turns
// while every lidar scans, so each point sits in the lidar frame of its own firing time. Deskewed
// with the sweep's base trajectory and the true extrinsic, every scan's points lie on their scene
// planes within 1.5x the point noise; without deskew the error is several times larger.
// "The noise" of a point is its expected spread along the plane normal, sqrt(s_r^2 + (r s_a)^2)
// (range sigma s_r, angle sigma s_a at range r; DESIGN.md noise model), and the measure is the RMS
// plane distance over all points divided by the RMS of that expected spread.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "rigcal/pipeline/deskew.h"
#include "rigcal/pipeline/keyframes.h"
#include "rigcal/sim/simulator.h"

using namespace rigcal;

namespace {

struct PlaneFit {
  double sum_d2 = 0.0, sum_noise2 = 0.0;
  std::size_t n = 0;
  double ratio() const { return n ? std::sqrt(sum_d2 / sum_noise2) : 0.0; }
};

// Adds every labelled point of `points` (lidar frame at stamp t_ns) to the plane-distance sums.
void accumulate(const sim::SimulationResult& sim, const sim::SimulatedLidar& l, const Eigen::Matrix3Xf& points,
                const std::vector<std::int32_t>& labels, std::int64_t t_ns, PlaneFit* fit) {
  const SE3 T_W_L = sim.T_W_B(t_ns) * l.T_B_L;
  const double sa = l.angle_sigma_deg * M_PI / 180.0;
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    const sim::ScenePlane* plane = labels[i] >= 0 ? sim.plane(labels[i]) : nullptr;
    if (!plane) continue;
    const Vec3 p_L = points.col(i).cast<double>();
    const double d = plane->normal.dot(T_W_L * p_L) - plane->offset;
    fit->sum_d2 += d * d;
    fit->sum_noise2 += l.range_sigma_m * l.range_sigma_m + std::pow(p_L.norm() * sa, 2);
    ++fit->n;
  }
}

}  // namespace

TEST(DeskewSim, NoisyContinuousSweepLiesOnItsPlanes) {
  sim::SimulationSettings s;
  s.rig = sim::builtinRig("car-roof-4");
  s.scene.kind = sim::SceneKind::kRoom;
  s.sweep.mode = sim::SweepMode::kContinuous;
  s.sweep.sweep_angle_deg = 60.0;
  s.sweep.rate_deg_s = 30.0;  // 3 deg per 100 ms scan: a 1.6 m lever arm moves ~8 cm during one
  s.seed = 5;
  s.num_threads = 2;
  const sim::SimulationResult sim = sim::simulate(s);
  ASSERT_TRUE(sim.ok) << sim.message;

  std::vector<std::int64_t> stamps;
  std::vector<SE3> poses;
  for (const auto& p : sim.poses) {
    stamps.push_back(p.stamp_ns);
    poses.push_back(p.T_W_B);
  }
  // A dense track (every 5 ms) of the true trajectory, as the calibration's interpolated one.
  std::vector<std::int64_t> dense_t;
  std::vector<SE3> dense_T;
  for (std::int64_t t = stamps.front() - 200000000; t <= stamps.back() + 200000000; t += 5000000) {
    dense_t.push_back(t);
    dense_T.push_back(sim.T_W_B(t));
  }
  const PoseTrack track(dense_t, dense_T);
  ASSERT_FALSE(track.empty());

  for (const auto& l : sim.lidars) {
    PlaneFit deskewed, raw;
    for (const Scan& scan : l.scans) {
      ASSERT_TRUE(scan.hasTime());
      ASSERT_TRUE(scan.hasLabels());
      const DeskewResult r = deskew(scan, track, l.T_B_L, scan.stamp_ns);
      ASSERT_TRUE(r.applied);
      ASSERT_EQ(r.dropped, 0u);
      accumulate(sim, l, r.scan.points, r.scan.label, scan.stamp_ns, &deskewed);
      accumulate(sim, l, scan.points, scan.label, scan.stamp_ns, &raw);
    }
    std::printf("%-6s %8zu points: RMS plane distance / noise = %.3f deskewed, %.3f without deskew\n",
                l.name.c_str(), deskewed.n, deskewed.ratio(), raw.ratio());
    ASSERT_GT(deskewed.n, 1000u) << l.name;
    EXPECT_LT(deskewed.ratio(), 1.5) << l.name;
    EXPECT_GT(raw.ratio(), 2.0 * deskewed.ratio()) << l.name << ": the sweep should distort visibly";
  }
}

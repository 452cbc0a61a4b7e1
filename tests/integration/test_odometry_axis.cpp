// The axis check of the scan-to-map odometry (scan_to_map_odometry.h, expected_step_axis): the
// lidar's steps are the base's conjugated by the extrinsic, so the angles between step axes agree;
// a step whose axis does not make the base's angle with an earlier step's ends the run there.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "rigcal/pipeline/scan_to_map_odometry.h"
#include "rigcal/sim/simulator.h"

using namespace rigcal;

namespace {

struct Sweep {
  std::vector<Scan> scans;          // one non-base lidar's keyframe scans
  OdometrySettings settings;        // with the base's step angles and first-step candidates
  std::vector<Vec3> axes;           // the base's step axes (entry 0 unused)
};

// car-roof-4 in the room, 6 stops 15 deg apart: lidar 1 (not the base) and the base's true steps.
Sweep sweep() {
  sim::SimulationSettings s;
  s.rig = sim::builtinRig("car-roof-4");
  s.scene.kind = sim::SceneKind::kRoom;
  s.sweep.stops = 6;
  s.sweep.sweep_angle_deg = 90.0;
  s.seed = 3;
  s.num_threads = 2;
  const sim::SimulationResult r = sim::simulate(s);
  EXPECT_TRUE(r.ok) << r.message;
  Sweep out;
  out.scans = r.lidars[1].scans;
  out.settings.max_stride = 1;
  // As the initial guess does: the 26 cube directions as first-step axes (turned by the base's angle).
  for (int a = -1; a <= 1; ++a)
    for (int b = -1; b <= 1; ++b)
      for (int c = -1; c <= 1; ++c)
        if (a != 0 || b != 0 || c != 0)
          out.settings.first_step_candidates.push_back(makeSE3(expSO3(Vec3(a, b, c).normalized()), Vec3::Zero()));
  out.settings.expected_step_angle_rad.assign(1, 0.0);
  out.axes.assign(1, Vec3::Zero());
  for (std::size_t j = 1; j < r.keyframe_stamps_ns.size(); ++j) {
    const Eigen::AngleAxisd step((r.T_W_B(r.keyframe_stamps_ns[j - 1]).inverse() * r.T_W_B(r.keyframe_stamps_ns[j])).linear());
    out.settings.expected_step_angle_rad.push_back(step.angle());
    out.axes.push_back(step.axis());
  }
  return out;
}

}  // namespace

TEST(OdometryAxis, TheBasesOwnAxesPassAndAnAxisTheLidarDoesNotTurnAboutSlipsThere) {
  const Sweep w = sweep();
  ASSERT_EQ(w.scans.size(), 6u);

  // The true axes: every scan registers.
  const OdometryResult truth = scanToMapOdometry(w.scans, w.settings, {}, "odometry", w.axes);
  EXPECT_TRUE(truth.ok) << truth.message;
  EXPECT_FALSE(truth.slipped);
  EXPECT_EQ(truth.T_0_i.size(), w.scans.size());

  // The base claims its step 2 turns about an axis at right angles to step 1's (the angles stay
  // right): the lidar's step 2 turns about step 1's axis, so the run ends at scan 2.
  std::vector<Vec3> wrong = w.axes;
  wrong[2] = w.axes[1].unitOrthogonal();
  const OdometryResult slip = scanToMapOdometry(w.scans, w.settings, {}, "odometry", wrong);
  EXPECT_FALSE(slip.ok);
  EXPECT_TRUE(slip.slipped);
  EXPECT_EQ(slip.failed_scan, 2);
  EXPECT_EQ(slip.T_0_i.size(), 2u);
  EXPECT_NE(slip.message.find("about an axis inconsistent with an earlier step's"), std::string::npos) << slip.message;

  // The angles alone cannot see it: without the axes the same run registers every scan.
  const OdometryResult angles_only = scanToMapOdometry(w.scans, w.settings, {}, "odometry");
  EXPECT_TRUE(angles_only.ok) << angles_only.message;
  EXPECT_EQ(angles_only.T_0_i.size(), w.scans.size());
}

// configs/rigs/*.yaml load into the same rigs as sim::builtinRig, and bad rig files are reported
// with the key and line.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "rigcal/sim/rig_yaml.h"
#include "rigcal/sim/rig.h"

using namespace rigcal;

namespace {
void expectSameRig(const sim::Rig& a, const sim::Rig& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.base_lidar, b.base_lidar);
  ASSERT_EQ(a.lidars.size(), b.lidars.size());
  for (std::size_t i = 0; i < a.lidars.size(); ++i) {
    const sim::RigLidar &x = a.lidars[i], &y = b.lidars[i];
    SCOPED_TRACE(x.name);
    EXPECT_EQ(x.name, y.name);
    EXPECT_LT(rotationDistance(x.T_B_L, y.T_B_L), 1e-12);
    EXPECT_LT(translationDistance(x.T_B_L, y.T_B_L), 1e-12);
    EXPECT_EQ(x.clock_offset_s, y.clock_offset_s);
    const sim::LidarModel &m = x.model, &n = y.model;
    EXPECT_EQ(m.kind, n.kind);
    ASSERT_EQ(m.vertical_angles_deg.size(), n.vertical_angles_deg.size());
    for (std::size_t c = 0; c < m.vertical_angles_deg.size(); ++c) {
      EXPECT_NEAR(m.vertical_angles_deg[c], n.vertical_angles_deg[c], 1e-12);
    }
    if (m.kind == sim::LidarKind::kSpinning) {
      EXPECT_EQ(m.azimuth_resolution_deg, n.azimuth_resolution_deg);
    }
    if (m.kind == sim::LidarKind::kRosette) {
      EXPECT_EQ(m.fov_shape, n.fov_shape);
      EXPECT_EQ(m.fov_h_deg, n.fov_h_deg);
      EXPECT_EQ(m.fov_v_deg, n.fov_v_deg);
      EXPECT_EQ(m.point_rate_hz, n.point_rate_hz);
      EXPECT_EQ(m.prism_rate_hz, n.prism_rate_hz);
      EXPECT_EQ(m.prism_ratio, n.prism_ratio);
    }
    EXPECT_EQ(m.scan_period_s, n.scan_period_s);
    EXPECT_EQ(m.min_range_m, n.min_range_m);
    EXPECT_EQ(m.max_range_m, n.max_range_m);
    EXPECT_EQ(m.noise.range_sigma_m, n.noise.range_sigma_m);
    EXPECT_EQ(m.noise.angle_sigma_deg, n.noise.angle_sigma_deg);
    EXPECT_EQ(m.noise.dropout, n.noise.dropout);
  }
}
}  // namespace

TEST(SimRigYaml, ShippedRigsMatchTheBuiltins) {
  for (const std::string name : {"car-roof-4", "mid100-avia"}) {
    const sim::RigFileResult r = sim::loadRigFile(std::string(RIGCAL_SOURCE_DIR) + "/configs/rigs/" + name + ".yaml");
    ASSERT_TRUE(r.ok) << r.error;
    std::string why;
    EXPECT_TRUE(r.rig.isValid(&why)) << why;
    expectSameRig(r.rig, sim::builtinRig(name));
  }
}

TEST(SimRigYaml, UnknownKeyIsAnErrorWithItsLine) {
  const std::string path = testing::TempDir() + "/bad_rig.yaml";
  std::ofstream(path) << "name: x\nbase_lidar: a\nlidars:\n  a:\n    type: spinning\n    chanels: 16\n";
  const sim::RigFileResult r = sim::loadRigFile(path);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find(":6: a.chanels: unknown key"), std::string::npos) << r.error;
  std::remove(path.c_str());
}

TEST(SimRigYaml, WrongTypeIsAnError) {
  const std::string path = testing::TempDir() + "/bad_rig2.yaml";
  std::ofstream(path) << "name: x\nbase_lidar: a\nlidars:\n  a:\n    min_range_m: near\n";
  const sim::RigFileResult r = sim::loadRigFile(path);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("min_range_m: wrong type"), std::string::npos) << r.error;
  std::remove(path.c_str());
}

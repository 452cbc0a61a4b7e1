// Config loading: the documented default.yaml equals the struct defaults, contract keys, and errors
// naming file, line and key path.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/covariance.h"
#include "io/config.h"
#include "io/error.h"

using namespace rigcal;

namespace {

std::string errorOf(const std::string& yaml) {
  try {
    parseConfig(yaml, "config.yaml", "/base");
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kConfig) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no error for:\n" << yaml;
  return {};
}

const char* kMinimal = "data: sweep\nbase_lidar: top\nlidars:\n  top: {}\n";

}  // namespace

TEST(Config, DefaultYamlDocumentsTheStructDefaults) {
  const Config c = loadConfig(std::string(RIGCAL_SOURCE_DIR) + "/configs/default.yaml");
  const Config d;
  EXPECT_EQ(c.data_dir, std::string(RIGCAL_SOURCE_DIR) + "/configs/sweep/");
  EXPECT_EQ(c.base_lidar, "top");
  ASSERT_EQ(c.lidars.size(), 3u);
  const LidarSettings ld;
  const LidarNoiseSettings nd;
  const LidarSettings& top = *c.lidar("top");
  EXPECT_EQ(top.min_range_m, ld.min_range_m);
  EXPECT_EQ(top.max_range_m, ld.max_range_m);
  ASSERT_TRUE(top.noise);
  EXPECT_EQ(top.noise->range_sigma_m, nd.range_sigma_m);
  EXPECT_EQ(top.noise->angle_sigma_deg, nd.angle_sigma_deg);
  EXPECT_EQ(c.capture.mode, d.capture.mode);
  EXPECT_EQ(c.capture.time_field, d.capture.time_field);
  EXPECT_EQ(c.capture.time_unit_s, d.capture.time_unit_s);
  EXPECT_EQ(c.capture.time_reference, d.capture.time_reference);
  EXPECT_EQ(c.capture.min_valid_points, d.capture.min_valid_points);
  EXPECT_EQ(c.keyframes.angle_deg, d.keyframes.angle_deg);
  EXPECT_EQ(c.keyframes.distance_m, d.keyframes.distance_m);
  EXPECT_EQ(c.keyframes.stop_and_go, d.keyframes.stop_and_go);
  EXPECT_EQ(c.keyframes.still_angle_deg, d.keyframes.still_angle_deg);
  EXPECT_EQ(c.keyframes.still_distance_m, d.keyframes.still_distance_m);
  EXPECT_EQ(c.uncertainty.enabled, d.uncertainty.enabled);
  EXPECT_EQ(c.uncertainty.jackknife_blocks, d.uncertainty.jackknife_blocks);
  EXPECT_EQ(c.uncertainty.grid_shifts, d.uncertainty.grid_shifts);
  EXPECT_EQ(c.uncertainty.root_size_factors, d.uncertainty.root_size_factors);
  EXPECT_EQ(c.uncertainty.consider_range_offset_m, d.uncertainty.consider_range_offset_m);
  EXPECT_EQ(c.uncertainty.consider_range_scale, d.uncertainty.consider_range_scale);
  EXPECT_EQ(c.uncertainty.consider_elevation_deg, d.uncertainty.consider_elevation_deg);
  EXPECT_EQ(c.uncertainty.consider_azimuth_deg, d.uncertainty.consider_azimuth_deg);
  EXPECT_EQ(c.uncertainty.resolve_iterations, d.uncertainty.resolve_iterations);
  EXPECT_EQ(c.max_stddev_rotation_deg, d.max_stddev_rotation_deg);
  EXPECT_EQ(c.max_stddev_translation_m, d.max_stddev_translation_m);
  EXPECT_EQ(c.max_stddev_rotation_deg, CovarianceSettings{}.max_stddev_rotation_deg);
  EXPECT_EQ(c.max_stddev_translation_m, CovarianceSettings{}.max_stddev_translation_m);
  EXPECT_EQ(c.threads, d.threads);
  // The documented example extrinsic: yaw 90 deg maps the lidar's x onto the base's y.
  const LidarSettings& left = *c.lidar("left");
  ASSERT_TRUE(left.initial_extrinsic);
  EXPECT_LT((left.initial_extrinsic->rotation() * Vec3::UnitX() - Vec3::UnitY()).norm(), 1e-12);
  EXPECT_LT((left.initial_extrinsic->translation() - Vec3(0.0, 0.6, -0.35)).norm(), 1e-12);
  EXPECT_FALSE(left.noise);
  EXPECT_FALSE(c.lidar("right")->initial_extrinsic);
  EXPECT_FALSE(c.lidar("right")->noise);
}

TEST(Config, SimulatorContractKeysAndDefaults) {
  const Config c = parseConfig(
      "data: /abs/sweep\nbase_lidar: top\nlidars:\n  top:\n    noise: {range_sigma_m: 0.01, angle_sigma_deg: 0.02}\n"
      "  rear:\n    initial_extrinsic: {translation_m: [-1.0, 0.0, 0.2], rpy_deg: [0.0, 10.0, 180.0]}\n"
      "  side:\n    initial_extrinsic: auto\ncapture: {mode: static}\n",
      "sim.yaml", "/elsewhere");
  EXPECT_EQ(c.data_dir, "/abs/sweep");
  ASSERT_EQ(c.lidars.size(), 3u);
  EXPECT_EQ(c.lidars[1].name, "rear");  // file order
  EXPECT_TRUE(c.lidars[0].initial_extrinsic);  // base: identity
  EXPECT_LT(c.lidars[0].initial_extrinsic->matrix().isIdentity(0.0) ? 0 : 1, 1);
  EXPECT_DOUBLE_EQ(c.lidars[0].noise->range_sigma_m, 0.01);
  const Vec3 rpy = rpyFromRotation(c.lidars[1].initial_extrinsic->rotation()) * 180.0 / M_PI;
  EXPECT_NEAR(rpy.y(), 10.0, 1e-9);
  EXPECT_NEAR(std::abs(rpy.z()), 180.0, 1e-9);
  EXPECT_FALSE(c.lidars[2].initial_extrinsic);
  EXPECT_EQ(c.capture.mode, CaptureMode::kStatic);
  EXPECT_EQ(c.lidars[2].max_range_m, LidarSettings{}.max_range_m);
  EXPECT_EQ(parseConfig(kMinimal, "m.yaml", "/base").data_dir, "/base/sweep");
}

TEST(Config, ReadOptionsCarryCaptureAndRanges) {
  const Config c = parseConfig(
      "data: d\nbase_lidar: a\nlidars:\n  a: {min_range_m: 1.5, max_range_m: 80}\n"
      "capture: {time_field: offset_time, time_unit: ns, time_reference: relative, min_valid_points: 7}\n",
      "c.yaml", "/");
  const ReadOptions o = c.readOptions("a");
  EXPECT_EQ(o.time_field, "offset_time");
  EXPECT_DOUBLE_EQ(o.time_unit_s, 1e-9);
  EXPECT_EQ(o.time_reference, TimeReference::kRelative);
  EXPECT_EQ(o.min_valid_points, 7u);
  EXPECT_EQ(o.min_range_m, 1.5);
  EXPECT_EQ(o.max_range_m, 80.0);
}

TEST(Config, DumpRoundTrips) {
  const Config c = loadConfig(std::string(RIGCAL_SOURCE_DIR) + "/configs/default.yaml");
  const std::string once = dumpConfig(c);
  const std::string twice = dumpConfig(parseConfig(once, "dump.yaml", "/"));
  EXPECT_EQ(once, twice);
}

TEST(Config, ErrorsNameFileLineAndKey) {
  struct Case {
    std::string yaml, expected;
  } cases[] = {
      {"data: d\nbase_lidar: top\nlidars:\n  top: {}\n  left:\n    initial_extrinsc: auto\n",
       "config.yaml:6: lidars.left.initial_extrinsc: unknown key (did you mean 'initial_extrinsic'?)"},
      {"data: d\nbase_lidar: top\nlidars:\n  top: {}\nuncertainty: {jackknife_blocks: 1}\n",
       "config.yaml:5: uncertainty: jackknife_blocks must be 0 (off) or >= 2"},
      {"data: d\nbase_lidar: top\nlidars:\n  top: {}\nuncertainty: {grid_shift: [0.5]}\n",
       "uncertainty.grid_shift: unknown key (did you mean 'grid_shifts'?)"},
      {"data: d\nbase_lidar: top\nlidars:\n  top: {}\nkeyframe: {angle_deg: 5}\n",
       "config.yaml:5: keyframe: unknown key (did you mean 'keyframes'?)"},
      {"data: d\nbase_lidar: top\nlidars:\n  top:\n    noise: {range_sigma_m: abc}\n",
       "config.yaml:5: lidars.top.noise.range_sigma_m: expected a number, found 'abc'"},
      {"data: d\nbase_lidar: top\nlidars:\n  top:\n    noise: {range_sigma_m: \"0.1\"}\n",
       "lidars.top.noise.range_sigma_m: expected a number"},
      {"data: d\nbase_lidar: top\nlidars:\n  top:\n    noise: {range_sigma_m: -0.1}\n",
       "config.yaml:5: lidars.top.noise.range_sigma_m: expected a value in (0, 10], found -0.1"},
      {"data: d\nbase_lidar: top\nlidars:\n  top: {}\n  l:\n    initial_extrinsic: {translation_m: [1, 2], rpy_deg: [0, 0, 0]}\n",
       "config.yaml:6: lidars.l.initial_extrinsic.translation_m: expected a list of 3 numbers, found a list"},
      {"data: d\nbase_lidar: top\nlidars:\n  top: {}\n  l:\n    initial_extrinsic: {translation_m: [1, 2, 3]}\n",
       "lidars.l.initial_extrinsic: required key 'rpy_deg' is missing"},
      {"data: d\nbase_lidar: top\nlidars:\n  top: {}\n  l:\n    initial_extrinsic: yes\n",
       "lidars.l.initial_extrinsic: expected a map"},
      {"data: d\nbase_lidar: top\nlidars:\n  top: {}\ncapture: {mode: field}\n",
       "config.yaml:5: capture.mode: expected sweep or static, found 'field'"},
      {"data: d\nbase_lidar: top\nlidars:\n  top: {}\ncapture: {time_unit: sec}\n", "capture.time_unit: expected s, ms, us or ns"},
      {"data: d\nbase_lidar: top\nlidars:\n  top: {}\nthreads: 1.5\n", "config.yaml:5: threads: expected an integer"},
      {"data: d\nbase_lidar: top\nlidars:\n  top: {}\nthreads: -1\n", "threads: expected an integer in [0, 1024]"},
      {"data: d\nbase_lidar: top\nlidars:\n  top: {}\nkeyframes: {stop_and_go: maybe}\n",
       "keyframes.stop_and_go: expected true or false"},
      {"data: d\nbase_lidar: top\nlidars:\n  top: {min_range_m: 5, max_range_m: 2}\n",
       "lidars.top.max_range_m: max_range_m must exceed min_range_m"},
      {"base_lidar: top\nlidars:\n  top: {}\n", "config.yaml:1: required key 'data' is missing"},
      {"data: d\nlidars:\n  top: {}\n", "required key 'base_lidar' is missing"},
      {"data: d\nbase_lidar: top\n", "required key 'lidars' is missing"},
      {"data: d\nbase_lidar: top\nlidars: []\n", "config.yaml:3: lidars: expected a map of lidar names"},
      {"data: d\nbase_lidar: front\nlidars:\n  top: {}\n", "config.yaml:2: base_lidar: 'front' is not one of the lidars"},
      {"data: d\nbase_lidar: top\nlidars:\n  top:\n    initial_extrinsic: {translation_m: [1, 0, 0], rpy_deg: [0, 0, 0]}\n",
       "lidars.top.initial_extrinsic: the base lidar's initial_extrinsic must be the identity"},
      {"data: d\nbase_lidar: top\nlidars:\n  top: {}\n  top: {}\n", "config.yaml:5: lidars.top: duplicate key"},
      {"data: d\nbase_lidar: top\nlidars:\n  top: {\n", "config.yaml:5: YAML syntax error"},
      {"", "empty config"},
      {"- a\n- b\n", "config.yaml:1: expected a map, found a list"},
      {"data: [a]\nbase_lidar: top\nlidars:\n  top: {}\n", "config.yaml:1: data: expected a folder path"},
  };
  for (const Case& c : cases) {
    const std::string m = errorOf(c.yaml);
    EXPECT_NE(m.find(c.expected), std::string::npos) << "message:  " << m << "\nexpected: " << c.expected;
  }
}

TEST(Config, MissingFile) {
  try {
    loadConfig("/nonexistent/rigcal.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kConfig);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/rigcal.yaml"), std::string::npos);
  }
}

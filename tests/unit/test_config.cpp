// Config loading: the documented default.yaml equals the struct defaults, contract keys, and errors
// naming file, line and key path.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <fstream>
#include <sstream>

#include "rigcal/core/covariance.h"
#include "rigcal/io/config.h"
#include "rigcal/io/load_capture.h"
#include "rigcal/core/error.h"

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

// Field-by-field comparisons of the calibrate sections' structs (a changed default in the struct
// or in configs/default.yaml fails the one field that changed).
void expectSame(const IcpSettings& c, const IcpSettings& d, const std::string& where) {
  SCOPED_TRACE(where);
  EXPECT_EQ(c.method, d.method);
  EXPECT_EQ(c.kernel, d.kernel);
  EXPECT_EQ(c.max_iterations, d.max_iterations);
  EXPECT_EQ(c.max_correspondence_distance_m, d.max_correspondence_distance_m);
  EXPECT_EQ(c.gate_rmse_factor, d.gate_rmse_factor);
  EXPECT_EQ(c.min_correspondence_distance_m, d.min_correspondence_distance_m);
  EXPECT_EQ(c.huber_delta_m, d.huber_delta_m);
  EXPECT_EQ(c.trimmed_fraction, d.trimmed_fraction);
  EXPECT_EQ(c.normal_neighbors, d.normal_neighbors);
  EXPECT_EQ(c.source_voxel_m, d.source_voxel_m);
  EXPECT_EQ(c.convergence_rotation_rad, d.convergence_rotation_rad);
  EXPECT_EQ(c.convergence_translation_m, d.convergence_translation_m);
  EXPECT_EQ(c.min_correspondences, d.min_correspondences);
}

void expectSame(const OdometrySettings& c, const OdometrySettings& d, const std::string& where) {
  SCOPED_TRACE(where);
  expectSame(c.icp, d.icp, where + ".icp");
  EXPECT_EQ(c.map_voxel_m, d.map_voxel_m);
  EXPECT_EQ(c.step_angle_tolerance_deg, d.step_angle_tolerance_deg);
  EXPECT_EQ(c.min_inlier_share, d.min_inlier_share);
  EXPECT_EQ(c.candidate_iterations, d.candidate_iterations);
  EXPECT_EQ(c.candidates_refined, d.candidates_refined);
  EXPECT_EQ(c.first_step_candidates.size(), d.first_step_candidates.size());
  EXPECT_EQ(c.expected_step_angle_rad, d.expected_step_angle_rad);
}

void expectSame(const ScheduleSettings& c, const ScheduleSettings& d) {
  EXPECT_EQ(c.rounds, d.rounds);
  EXPECT_EQ(c.stages, d.stages);
  const LmSettings &cl = c.stage.lm, &dl = d.stage.lm;
  EXPECT_EQ(cl.max_iterations, dl.max_iterations);
  EXPECT_EQ(cl.initial_damping, dl.initial_damping);
  EXPECT_EQ(cl.damping, dl.damping);
  EXPECT_EQ(cl.diagonal_floor, dl.diagonal_floor);
  EXPECT_EQ(cl.max_damping, dl.max_damping);
  EXPECT_EQ(cl.step_tolerance_rad, dl.step_tolerance_rad);
  EXPECT_EQ(cl.step_tolerance_m, dl.step_tolerance_m);
  EXPECT_EQ(cl.relative_cost_tolerance, dl.relative_cost_tolerance);
  EXPECT_EQ(c.stage.robust.kernel, d.stage.robust.kernel);
  EXPECT_EQ(c.stage.robust.scale, d.stage.robust.scale);
  EXPECT_EQ(c.stage.pose_stage_max_stddev_rad, d.stage.pose_stage_max_stddev_rad);
  EXPECT_EQ(c.stage.pose_stage_max_stddev_m, d.stage.pose_stage_max_stddev_m);
  // Not config keys (calibrate sets them): still equal to the struct's.
  EXPECT_EQ(c.stage.noise_sigma_m, d.stage.noise_sigma_m);
  EXPECT_EQ(c.stage.num_threads, d.stage.num_threads);
  EXPECT_EQ(c.stage.gauge_keyframe, d.stage.gauge_keyframe);
}

void expectSame(const VoxelSettings& c, const VoxelSettings& d) {
  EXPECT_EQ(c.root_voxel_size_m, d.root_voxel_size_m);
  EXPECT_EQ(c.max_depth, d.max_depth);
  EXPECT_EQ(c.plane_threshold, d.plane_threshold);
  EXPECT_EQ(c.line_floor, d.line_floor);
  EXPECT_EQ(c.outlier_sigma, d.outlier_sigma);
  EXPECT_EQ(c.outlier_iterations, d.outlier_iterations);
  EXPECT_EQ(c.min_points, d.min_points);
  EXPECT_EQ(c.min_scans, d.min_scans);
  EXPECT_EQ(c.edge_features, d.edge_features);
  EXPECT_EQ(c.keep_point_indices, d.keep_point_indices);
  EXPECT_EQ(c.num_threads, d.num_threads);
  EXPECT_EQ(c.grid_reuse_tolerance_m, d.grid_reuse_tolerance_m);
  ASSERT_EQ(c.schedule.size(), d.schedule.size());
  for (std::size_t r = 0; r < c.schedule.size(); ++r) {
    EXPECT_EQ(c.schedule[r].root_voxel_size_m, d.schedule[r].root_voxel_size_m) << "round " << r;
    EXPECT_EQ(c.schedule[r].plane_threshold, d.schedule[r].plane_threshold) << "round " << r;
  }
}

void expectSame(const InitialGuessSettings& c, const InitialGuessSettings& d) {
  expectSame(c.odometry, d.odometry, "initial_guess.odometry");
  const HandEyeSettings &ch = c.hand_eye, &dh = d.hand_eye;
  EXPECT_EQ(ch.min_pair_rotation_deg, dh.min_pair_rotation_deg);
  EXPECT_EQ(ch.max_pair_rotation_deg, dh.max_pair_rotation_deg);
  EXPECT_EQ(ch.max_pairs, dh.max_pairs);
  EXPECT_EQ(ch.eps_times_translation, dh.eps_times_translation);
  EXPECT_EQ(ch.huber_rotation_deg, dh.huber_rotation_deg);
  EXPECT_EQ(ch.huber_translation_m, dh.huber_translation_m);
  EXPECT_EQ(ch.max_iterations, dh.max_iterations);
  EXPECT_EQ(ch.min_axis_spread, dh.min_axis_spread);
  EXPECT_EQ(c.overlap_keyframes, d.overlap_keyframes);
  expectSame(c.overlap_icp, d.overlap_icp, "initial_guess.overlap_icp");
  EXPECT_EQ(c.base_map_voxel_m, d.base_map_voxel_m);
  EXPECT_EQ(c.axis_search_step_deg, d.axis_search_step_deg);
  EXPECT_EQ(c.axis_search_skip_ratio, d.axis_search_skip_ratio);
  EXPECT_EQ(c.max_rig_extent_m, d.max_rig_extent_m);
  EXPECT_EQ(c.max_hand_eye_rotation_rms_deg, d.max_hand_eye_rotation_rms_deg);
  EXPECT_EQ(c.normal_search_step_deg, d.normal_search_step_deg);
  EXPECT_EQ(c.normal_search_keyframes, d.normal_search_keyframes);
  EXPECT_EQ(c.normal_search_cell_deg, d.normal_search_cell_deg);
  EXPECT_EQ(c.normal_search_candidates, d.normal_search_candidates);
  EXPECT_EQ(c.normal_search_separation_deg, d.normal_search_separation_deg);
  EXPECT_EQ(c.overlap_max_rotation_deg, d.overlap_max_rotation_deg);
  EXPECT_EQ(c.overlap_max_translation_m, d.overlap_max_translation_m);
  EXPECT_EQ(c.static_search_radius_deg, d.static_search_radius_deg);
  EXPECT_EQ(c.static_search_step_deg, d.static_search_step_deg);
  EXPECT_EQ(c.static_search_candidates, d.static_search_candidates);
  EXPECT_EQ(c.static_fine_share_margin, d.static_fine_share_margin);
  EXPECT_EQ(c.static_candidate_iterations, d.static_candidate_iterations);
  EXPECT_EQ(c.static_refine_candidates, d.static_refine_candidates);
  EXPECT_EQ(c.static_score_distance_m, d.static_score_distance_m);
}

void expectSame(const RigOdometrySettings& c, const RigOdometrySettings& d) {
  expectSame(c.odometry, d.odometry, "trajectory.odometry");
  EXPECT_EQ(c.min_base_inlier_share, d.min_base_inlier_share);
  EXPECT_EQ(c.min_rig_inlier_share, d.min_rig_inlier_share);
  EXPECT_EQ(c.search_yaw_deg, d.search_yaw_deg);
  EXPECT_EQ(c.turn_direction, d.turn_direction);
  EXPECT_EQ(c.max_pair_dt_s, d.max_pair_dt_s);
  EXPECT_EQ(c.max_scan_stride, d.max_scan_stride);
}

void expectSame(const CovarianceSettings& c, const CovarianceSettings& d) {
  EXPECT_EQ(c.max_stddev_rotation_deg, d.max_stddev_rotation_deg);
  EXPECT_EQ(c.max_stddev_translation_m, d.max_stddev_translation_m);
  EXPECT_EQ(c.relative_eigen_floor, d.relative_eigen_floor);
}

void expectSame(const UncertaintySettings& c, const UncertaintySettings& d) {
  EXPECT_EQ(c.enabled, d.enabled);
  EXPECT_EQ(c.jackknife_blocks, d.jackknife_blocks);
  EXPECT_EQ(c.grid_shifts, d.grid_shifts);
  EXPECT_EQ(c.root_size_factors, d.root_size_factors);
  EXPECT_EQ(c.consider_range_offset_m, d.consider_range_offset_m);
  EXPECT_EQ(c.consider_range_scale, d.consider_range_scale);
  EXPECT_EQ(c.consider_elevation_deg, d.consider_elevation_deg);
  EXPECT_EQ(c.consider_azimuth_deg, d.consider_azimuth_deg);
  EXPECT_EQ(c.resolve_iterations, d.resolve_iterations);
}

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
  const StopDetectionSettings sd;
  EXPECT_EQ(c.keyframes.stop_detection.enabled, sd.enabled);
  EXPECT_EQ(c.keyframes.stop_detection.motion, sd.motion);
  EXPECT_EQ(c.keyframes.stop_detection.still_angle_deg, sd.still_angle_deg);
  EXPECT_EQ(c.keyframes.stop_detection.still_distance_m, sd.still_distance_m);
  EXPECT_EQ(c.keyframes.stop_detection.min_scans, sd.min_scans);
  EXPECT_EQ(c.keyframes.stop_detection.max_scans, sd.max_scans);
  EXPECT_EQ(c.keyframes.stop_detection.voxel_m, sd.voxel_m);
  EXPECT_EQ(c.threads, d.threads);
  // The calibrate sections, against default-constructed structs (not against Config's members, so
  // a default set in Config instead of the struct fails too).
  expectSame(c.solver, ScheduleSettings{});
  expectSame(c.association, VoxelSettings{});
  expectSame(c.initial_guess, InitialGuessSettings{});
  expectSame(c.trajectory, RigOdometrySettings{});
  expectSame(c.covariance, CovarianceSettings{});
  expectSame(c.uncertainty, UncertaintySettings{});
  const CheckThresholds check;
  EXPECT_EQ(c.check.min_rotation_deg, check.min_rotation_deg);
  EXPECT_EQ(c.check.min_covisible_features, check.min_covisible_features);
  EXPECT_EQ(c.check.min_planes, check.min_planes);
  // Every section is written out in the file (a key missing from it would pass the comparison by
  // keeping the default): the dump of the file equals the dump of the defaults apart from the
  // example lidars, and the file names each key the dump names.
  Config defaults = c;
  defaults.solver = ScheduleSettings{};
  defaults.association = VoxelSettings{};
  defaults.initial_guess = InitialGuessSettings{};
  defaults.trajectory = RigOdometrySettings{};
  defaults.covariance = CovarianceSettings{};
  defaults.uncertainty = UncertaintySettings{};
  defaults.check = CheckThresholds{};
  EXPECT_EQ(dumpConfig(c), dumpConfig(defaults));
  std::ifstream in(std::string(RIGCAL_SOURCE_DIR) + "/configs/default.yaml");
  std::stringstream file;
  file << in.rdbuf();
  const std::string text = "\n" + file.str();
  std::istringstream dump(dumpConfig(c));
  int keys = 0;
  for (std::string line; std::getline(dump, line);) {
    const std::size_t indent = line.find_first_not_of(' '), colon = line.find(':');
    if (indent == std::string::npos || line[indent] == '-' || colon == std::string::npos) continue;
    const std::string key = line.substr(0, colon + 1);  // with its indentation
    EXPECT_NE(text.find("\n" + key), std::string::npos) << "configs/default.yaml does not write '" << key << "'";
    ++keys;
  }
  EXPECT_GT(keys, 100);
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

TEST(Config, CalibrateSectionsReachCalibrateSettings) {
  const Config c = parseConfig(std::string(kMinimal) +
                                   "solver:\n"
                                   "  rounds: 2\n"
                                   "  stages: [extrinsics, joint]\n"
                                   "  lm: {max_iterations: 7, damping: identity, max_damping: 1e12}\n"
                                   "  robust: {kernel: cauchy, scale: 2.5}\n"
                                   "  pose_stage_max_stddev_deg: 0.2\n"
                                   "association:\n"
                                   "  max_depth: 4\n"
                                   "  min_points: 12\n"
                                   "  edge_features: true\n"
                                   "  schedule:\n"
                                   "    - {root_voxel_size_m: 3.0, plane_threshold: 0.05}\n"
                                   "initial_guess:\n"
                                   "  odometry: {map_voxel_m: 0.2, icp: {max_iterations: 9}}\n"
                                   "  hand_eye: {max_pairs: 50, huber_translation_m: 0.05}\n"
                                   "  overlap_icp: {method: point_to_point, kernel: trimmed}\n"
                                   "  static_search_step_deg: 20\n"
                                   "trajectory:\n"
                                   "  search_yaw_deg: [10, -10]\n"
                                   "  turn_direction: 1\n"
                                   "  odometry: {candidates_refined: 2}\n"
                                   "covariance: {max_stddev_rotation_deg: 0.2, max_stddev_translation_m: 0.02, "
                                   "relative_eigen_floor: 1e-6}\n"
                                   "uncertainty: {jackknife_blocks: 4, grid_shifts: [0.25, 0.5], "
                                   "consider_range_offset_m: 0.002}\n"
                                   "threads: 3\n",
                               "c.yaml", "/");
  const CalibrateSettings s = io::calibrateSettings(c);
  EXPECT_EQ(s.schedule.rounds, 2);
  EXPECT_EQ(s.schedule.stages, (std::vector<Stage>{Stage::kExtrinsicsOnly, Stage::kJoint}));
  EXPECT_EQ(s.schedule.stage.lm.max_iterations, 7);
  EXPECT_EQ(s.schedule.stage.lm.damping, DampingKind::kIdentity);
  EXPECT_EQ(s.schedule.stage.lm.max_damping, 1e12);
  EXPECT_EQ(s.schedule.stage.lm.initial_damping, LmSettings{}.initial_damping);  // absent: default
  EXPECT_EQ(s.schedule.stage.robust.kernel, RobustKernel::kCauchy);
  EXPECT_EQ(s.schedule.stage.robust.scale, 2.5);
  EXPECT_DOUBLE_EQ(s.schedule.stage.pose_stage_max_stddev_rad, 0.2 * M_PI / 180.0);
  EXPECT_EQ(s.association.max_depth, 4);
  EXPECT_EQ(s.association.min_points, 12);
  EXPECT_TRUE(s.association.edge_features);
  ASSERT_EQ(s.association.schedule.size(), 1u);
  EXPECT_EQ(s.association.schedule[0].root_voxel_size_m, 3.0);
  EXPECT_EQ(s.association.schedule[0].plane_threshold, 0.05);
  EXPECT_EQ(s.initial_guess.odometry.map_voxel_m, 0.2);
  EXPECT_EQ(s.initial_guess.odometry.icp.max_iterations, 9);
  EXPECT_EQ(s.initial_guess.odometry.icp.method, IcpMethod::kPointToPlane);  // OdometrySettings' default kept
  EXPECT_EQ(s.initial_guess.hand_eye.max_pairs, 50u);
  EXPECT_EQ(s.initial_guess.hand_eye.huber_translation_m, 0.05);
  EXPECT_EQ(s.initial_guess.overlap_icp.method, IcpMethod::kPointToPointFs3r);
  EXPECT_EQ(s.initial_guess.overlap_icp.kernel, IcpRobustKernel::kTrimmed);
  EXPECT_EQ(s.initial_guess.overlap_icp.max_correspondence_distance_m,
            InitialGuessSettings{}.overlap_icp.max_correspondence_distance_m);
  EXPECT_EQ(s.initial_guess.static_search_step_deg, 20.0);
  EXPECT_EQ(s.trajectory.search_yaw_deg, (std::vector<double>{10.0, -10.0}));
  EXPECT_EQ(s.trajectory.turn_direction, 1);
  EXPECT_EQ(s.trajectory.odometry.candidates_refined, 2);
  EXPECT_EQ(s.covariance.max_stddev_rotation_deg, 0.2);
  EXPECT_EQ(s.covariance.max_stddev_translation_m, 0.02);
  EXPECT_EQ(s.covariance.relative_eigen_floor, 1e-6);
  EXPECT_EQ(s.uncertainty.jackknife_blocks, 4);
  EXPECT_EQ(s.uncertainty.grid_shifts, (std::vector<double>{0.25, 0.5}));
  EXPECT_EQ(s.uncertainty.consider_range_offset_m, 0.002);
  EXPECT_EQ(s.uncertainty.root_size_factors, UncertaintySettings{}.root_size_factors);  // absent: default
  EXPECT_EQ(s.num_threads, 3);
  std::string why;
  EXPECT_TRUE(s.isValid(&why)) << why;
  // The dump carries every changed value: it parses back to the same settings and the same dump.
  const std::string once = dumpConfig(c);
  const Config back = parseConfig(once, "dump.yaml", "/");
  EXPECT_EQ(dumpConfig(back), once);
  EXPECT_EQ(back.solver.stages, c.solver.stages);
  EXPECT_EQ(back.trajectory.search_yaw_deg, c.trajectory.search_yaw_deg);
  EXPECT_EQ(back.initial_guess.overlap_icp.kernel, IcpRobustKernel::kTrimmed);
  EXPECT_EQ(back.association.schedule.size(), 1u);
  EXPECT_NE(once.find("  rounds: 2\n"), std::string::npos) << once;
}

TEST(Config, CheckSectionSetsTheThresholds) {
  const Config c = parseConfig(std::string(kMinimal) + "check:\n  min_rotation_deg: 90.5\n  min_covisible_features: 7\n  min_planes: 0\n",
                               "config.yaml", "/base");
  EXPECT_EQ(c.check.min_rotation_deg, 90.5);
  EXPECT_EQ(c.check.min_covisible_features, 7);
  EXPECT_EQ(c.check.min_planes, 0);
  // It parses back from the dump, and calibrate's settings do not depend on it.
  const Config back = parseConfig(dumpConfig(c), "dump.yaml", "/base");
  EXPECT_EQ(back.check.min_rotation_deg, 90.5);
  EXPECT_EQ(back.check.min_covisible_features, 7);
  EXPECT_EQ(back.check.min_planes, 0);
}

TEST(Config, CalibrateSectionErrorsNameFileLineAndKey) {
  const std::string m = kMinimal;
  struct Case {
    std::string yaml, expected;
  } cases[] = {
      {m + "solvr: {rounds: 2}\n", "config.yaml:5: solvr: unknown key (did you mean 'solver'?)"},
      {m + "solver:\n  lm: {max_iteration: 5}\n",
       "config.yaml:6: solver.lm.max_iteration: unknown key (did you mean 'max_iterations'?)"},
      {m + "solver:\n  rounds: two\n", "config.yaml:6: solver.rounds: expected an integer, found 'two'"},
      {m + "solver:\n  rounds: 0\n", "solver.rounds: expected an integer in [1, 1000], found 0"},
      {m + "solver:\n  stages: [poses, jiont]\n",
       "config.yaml:6: solver.stages[1]: expected poses, extrinsics or joint, found 'jiont'"},
      {m + "solver:\n  stages: []\n", "solver.stages: expected at least one stage"},
      {m + "solver:\n  stages: joint\n", "solver.stages: expected a list, found 'joint'"},
      {m + "solver:\n  robust: {kernel: tukey}\n", "solver.robust.kernel: expected none, huber or cauchy"},
      // A cross-field rule of the struct's isValid: a config error at its section.
      {m + "solver:\n  lm: {initial_damping: 10, max_damping: 1}\n",
       "config.yaml:6: solver.lm: max_damping must exceed initial_damping"},
      {m + "association:\n  max_depth: 17\n", "association.max_depth: expected an integer in [0, 16], found 17"},
      {m + "association:\n  schedule:\n    - {root_voxel_size_m: 2.0, plane_thresh: 0.1}\n",
       "config.yaml:7: association.schedule[0].plane_thresh: unknown key (did you mean 'plane_threshold'?)"},
      {m + "association:\n  schedule: [3]\n", "association.schedule[0]: expected {root_voxel_size_m"},
      {m + "association:\n  outlier_sigma: 0.5\n",
       "config.yaml:6: association: outlier_sigma must be 0 (off) or at least 1"},
      {m + "initial_guess:\n  hand_eye: {min_pair_rotation_deg: 30, max_pair_rotation_deg: 20}\n",
       "config.yaml:6: initial_guess.hand_eye: max_pair_rotation_deg must be in (min_pair_rotation_deg, 180] (is 20)"},
      {m + "initial_guess:\n  overlap_icp: {min_correspondence_distance_m: 0.8}\n",
       "initial_guess.overlap_icp: min_correspondence_distance_m must be in [0, max_correspondence_distance_m] (is 0.8)"},
      {m + "initial_guess:\n  overlap_icp: {method: plane}\n",
       "initial_guess.overlap_icp.method: expected point_to_point or point_to_plane, found 'plane'"},
      {m + "initial_guess:\n  odometry:\n    icp: {kernel: [huber]}\n",
       "config.yaml:7: initial_guess.odometry.icp.kernel: expected none, huber or trimmed, found a list"},
      {m + "initial_guess:\n  hand_eye: {max_pairs: 1}\n", "initial_guess.hand_eye.max_pairs: expected an integer in [2,"},
      {m + "trajectory:\n  turn_direction: 2\n", "trajectory.turn_direction: expected an integer in [-1, 1], found 2"},
      {m + "trajectory:\n  search_yaw_deg: [10, abc]\n",
       "config.yaml:6: trajectory.search_yaw_deg[1]: expected a number, found 'abc'"},
      {m + "trajectory:\n  search_yaw_deg: [200]\n", "trajectory.search_yaw_deg[0]: expected a value in [-180, 180]"},
      {m + "trajectory:\n  odometry: {min_inlier_share: 1.5}\n",
       "trajectory.odometry.min_inlier_share: expected a value in [0, 1], found 1.5"},
      {m + "covariance:\n  max_stddev_rotation_deg: 0\n",
       "config.yaml:6: covariance.max_stddev_rotation_deg: expected a value in (0, 180], found 0"},
      {m + "covariance:\n  relative_eigen_floor: 1\n",
       "config.yaml:6: covariance: relative_eigen_floor must be in [0, 1) (is 1)"},
      {m + "covariance:\n  max_stddev_rotation: 0.1\n",
       "covariance.max_stddev_rotation: unknown key (did you mean 'max_stddev_rotation_deg'?)"},
      {m + "covariance: 0.1\n", "config.yaml:5: covariance: expected a map, found '0.1'"},
      {m + "check:\n  min_planes: -1\n", "config.yaml:6: check.min_planes: expected an integer in [0, 100000000], found -1"},
      {m + "check:\n  min_rotation_deg: -5\n", "config.yaml:6: check.min_rotation_deg: expected a value in [0, 10000], found -5"},
      {m + "check: {min_covisible: 3}\n",
       "config.yaml:5: check.min_covisible: unknown key (did you mean 'min_covisible_features'?)"},
      // A lidar's noise: its isValid after the keys are read.
      {"data: sweep\nbase_lidar: top\nlidars:\n  top: {noise: {range_sigma_m: 0}}\n",
       "lidars.top.noise.range_sigma_m: expected a value in (0, 10], found 0"},
      // The line of the field a cross-field rule names.
      {m + "initial_guess:\n  hand_eye:\n    min_pair_rotation_deg: 30\n    max_pair_rotation_deg: 20\n",
       "config.yaml:8: initial_guess.hand_eye: max_pair_rotation_deg must be in (min_pair_rotation_deg, 180]"},
  };
  for (const Case& c : cases) {
    const std::string msg = errorOf(c.yaml);
    EXPECT_NE(msg.find(c.expected), std::string::npos) << "message:  " << msg << "\nexpected: " << c.expected;
  }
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
      {"data: d\nbase_lidar: top\nlidars:\n  top: {}\nkeyframes: {stop_detection: {motion: imu}}\n",
       "keyframes.stop_detection.motion: expected auto, poses or lidar, found 'imu'"},
      {"data: d\nbase_lidar: top\nlidars:\n  top: {}\nkeyframes:\n  stop_detection: {min_scans: 0}\n",
       "config.yaml:6: keyframes.stop_detection.min_scans: expected an integer in [1, 1000000]"},
      {"data: d\nbase_lidar: top\nlidars:\n  top: {min_range_m: 5, max_range_m: 2}\n",
       "lidars.top.max_range_m: max_range_m must exceed min_range_m"},
      {"base_lidar: top\nlidars:\n  top: {}\n", "config.yaml:1: required key 'data' is missing"},
      {"data: d\nlidars:\n  top: {}\n", "required key 'base_lidar' is missing"},
      {"data: d\nbase_lidr: top\nlidars:\n  top: {}\n",
       "config.yaml:2: base_lidr: unknown key (did you mean 'base_lidar'?)"},
      {"dat: d\nbase_lidar: top\nlidars:\n  top: {}\n", "config.yaml:1: dat: unknown key (did you mean 'data'?)"},
      {"data: d\nbase_lidar: top\n", "required key 'lidars' is missing"},
      {"data: d\nbase_lidar: top\nlidars: []\n", "config.yaml:3: lidars: expected a map of lidar names"},
      {"data: d\nbase_lidar: front\nlidars:\n  top: {}\n", "config.yaml:2: base_lidar: 'front' is not one of the lidars"},
      {"data: d\nbase_lidar: top\nlidars:\n  top:\n    initial_extrinsic: {translation_m: [1, 0, 0], rpy_deg: [0, 0, 0]}\n",
       "lidars.top.initial_extrinsic: the base lidar's initial_extrinsic must be the identity"},
      {"data: d\nbase_lidar: top\nlidars:\n  top: {}\n  top: {}\n", "config.yaml:5: lidars.top: duplicate key"},
      {"data: d\nbase_lidar: top\nlidars:\n  top: {\n", "config.yaml:5: YAML syntax error"},
      {"", "empty config"},
      {"- a\n- b\n", "config.yaml:1: expected a map, found a list"},
      {"data: [a]\nbase_lidar: top\nlidars:\n  top: {}\n",
       "config.yaml:1: data: expected a ROS bag (.mcap, .db3, .bag or a rosbag2 folder), found 'a'"},
      {"data: {a: 1}\nbase_lidar: top\nlidars:\n  top: {}\n", "config.yaml:1: data: expected a folder path or a ROS bag"},
      {"data: run.mcap\nbase_lidar: top\nlidars:\n  top: {}\n",
       "config.yaml:4: lidars.top: required key 'topic' is missing: `data` is a ROS bag"},
      {"data: sweep\nbase_lidar: top\nlidars:\n  top: {topic: /points}\n",
       "config.yaml:4: lidars.top.topic: a topic names the lidar's messages in a ROS bag"},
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

// The calibrate sections of the config (docs/config.md): solver (ScheduleSettings), association
// (VoxelSettings), initial_guess (InitialGuessSettings), trajectory (RigOdometrySettings) and
// covariance (CovarianceSettings), uncertainty (UncertaintySettings) and check (CheckThresholds), read into Config and written back by dumpConfig. Keys are the
// struct fields; absent keys keep the struct's in-class default.
#include <cmath>
#include <cstddef>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "config_reader.h"

namespace rigcal::config_detail {
namespace {

const Names<Stage> kStageNames = {{"poses", Stage::kPosesOnly}, {"extrinsics", Stage::kExtrinsicsOnly}, {"joint", Stage::kJoint}};
const Names<DampingKind> kDampingNames = {{"identity", DampingKind::kIdentity}, {"diagonal", DampingKind::kDiagonal}};
const Names<RobustKernel> kRobustNames = {
    {"none", RobustKernel::kNone}, {"huber", RobustKernel::kHuber}, {"cauchy", RobustKernel::kCauchy}};
const Names<IcpMethod> kIcpMethodNames = {{"point_to_point", IcpMethod::kPointToPointFs3r},
                                          {"point_to_plane", IcpMethod::kPointToPlane}};
const Names<IcpRobustKernel> kIcpKernelNames = {
    {"none", IcpRobustKernel::kNone}, {"huber", IcpRobustKernel::kHuber}, {"trimmed", IcpRobustKernel::kTrimmed}};

void bindLm(MapReader& r, LmSettings& s) {
  r.known({"max_iterations", "initial_damping", "damping", "diagonal_floor", "max_damping", "step_tolerance_rad",
           "step_tolerance_m", "relative_cost_tolerance"});
  integerField(r, "max_iterations", s.max_iterations, 1, 1'000'000);
  r.number("initial_damping", s.initial_damping, 0.0, HUGE_VAL, true);
  choice(r, "damping", s.damping, kDampingNames);
  r.number("diagonal_floor", s.diagonal_floor, 0.0, HUGE_VAL, true);
  r.number("max_damping", s.max_damping, 0.0, HUGE_VAL, true);
  r.number("step_tolerance_rad", s.step_tolerance_rad, 0.0);
  r.number("step_tolerance_m", s.step_tolerance_m, 0.0);
  r.number("relative_cost_tolerance", s.relative_cost_tolerance, 0.0);
}

void bindRobust(MapReader& r, RobustSettings& s) {
  r.known({"kernel", "scale"});
  choice(r, "kernel", s.kernel, kRobustNames);
  r.number("scale", s.scale, 0.0, HUGE_VAL, true);
}

void bindSolver(MapReader& r, ScheduleSettings& s) {
  r.known({"rounds", "stages", "lm", "robust", "pose_stage_max_stddev_deg", "pose_stage_max_stddev_m"});
  integerField(r, "rounds", s.rounds, 1, 1000);
  list(r, "stages", s.stages, [&](const YAML::Node& n, const std::string& path) {
    return choiceOf(r, n, path, kStageNames);
  });
  if (r.has("stages") && s.stages.empty()) r.fail(r.constNode()["stages"], "expected at least one stage", "stages");
  section(r, "lm", s.stage.lm, bindLm);
  section(r, "robust", s.stage.robust, bindRobust);
  if (r.has("pose_stage_max_stddev_deg")) {
    double deg = degreesOf(s.stage.pose_stage_max_stddev_rad);
    r.number("pose_stage_max_stddev_deg", deg, 0.0, 180.0, true);
    s.stage.pose_stage_max_stddev_rad = radiansOf(deg);
  }
  r.number("pose_stage_max_stddev_m", s.stage.pose_stage_max_stddev_m, 0.0, 1e4, true);
}

void bindAssociation(MapReader& r, VoxelSettings& s) {
  r.known({"root_voxel_size_m", "max_depth", "plane_threshold", "line_floor", "outlier_sigma", "outlier_iterations",
           "min_points", "min_scans", "edge_features", "grid_reuse_tolerance_m", "schedule"});
  r.number("root_voxel_size_m", s.root_voxel_size_m, 0.0, 1e4, true);
  integerField(r, "max_depth", s.max_depth, 0, 16);
  r.number("plane_threshold", s.plane_threshold, 0.0, 1.0, true);
  r.number("line_floor", s.line_floor, 0.0, 1.0);
  r.number("outlier_sigma", s.outlier_sigma, 0.0, 1e3);
  integerField(r, "outlier_iterations", s.outlier_iterations, 1, 1000);
  integerField(r, "min_points", s.min_points, 3, 100'000'000);
  integerField(r, "min_scans", s.min_scans, 1, 100'000'000);
  r.boolean("edge_features", s.edge_features);
  r.number("grid_reuse_tolerance_m", s.grid_reuse_tolerance_m, 0.0, 1e4);
  list(r, "schedule", s.schedule, [&](const YAML::Node& n, const std::string& path) {
    AssociationRound round;
    if (!n.IsMap()) r.fail(n, "expected {root_voxel_size_m: L, plane_threshold: gamma}, found " + describe(n), path);
    MapReader rr(n, r.keyPath(path), r.file());
    rr.known({"root_voxel_size_m", "plane_threshold"});
    rr.number("root_voxel_size_m", round.root_voxel_size_m, 0.0, 1e4, true);
    rr.number("plane_threshold", round.plane_threshold, 0.0, 1.0, true);
    rr.finish();
    return round;
  });
}

void bindIcp(MapReader& r, IcpSettings& s) {
  r.known({"method", "kernel", "max_iterations", "max_correspondence_distance_m", "gate_rmse_factor",
           "min_correspondence_distance_m", "huber_delta_m", "trimmed_fraction", "normal_neighbors", "source_voxel_m",
           "convergence_rotation_rad", "convergence_translation_m", "min_correspondences"});
  choice(r, "method", s.method, kIcpMethodNames);
  choice(r, "kernel", s.kernel, kIcpKernelNames);
  integerField(r, "max_iterations", s.max_iterations, 1, 1'000'000);
  r.number("max_correspondence_distance_m", s.max_correspondence_distance_m, 0.0, 1e4, true);
  r.number("gate_rmse_factor", s.gate_rmse_factor, 0.0, 1e4);
  r.number("min_correspondence_distance_m", s.min_correspondence_distance_m, 0.0, 1e4);
  r.number("huber_delta_m", s.huber_delta_m, 0.0, 1e4, true);
  r.number("trimmed_fraction", s.trimmed_fraction, 0.0, 1.0, true);
  integerField(r, "normal_neighbors", s.normal_neighbors, 3, 10'000);
  r.number("source_voxel_m", s.source_voxel_m, 0.0, 1e4);
  r.number("convergence_rotation_rad", s.convergence_rotation_rad, 0.0, M_PI);
  r.number("convergence_translation_m", s.convergence_translation_m, 0.0, 1e4);
  sizeField(r, "min_correspondences", s.min_correspondences, 3, 100'000'000);
}

void bindOdometry(MapReader& r, OdometrySettings& s) {
  r.known({"icp", "map_voxel_m", "step_angle_tolerance_deg", "min_inlier_share", "candidate_iterations",
           "candidates_refined"});
  section(r, "icp", s.icp, bindIcp);
  r.number("map_voxel_m", s.map_voxel_m, 0.0, 1e4, true);
  r.number("step_angle_tolerance_deg", s.step_angle_tolerance_deg, 0.0, 180.0, true);
  r.number("min_inlier_share", s.min_inlier_share, 0.0, 1.0);
  integerField(r, "candidate_iterations", s.candidate_iterations, 1, 1'000'000);
  integerField(r, "candidates_refined", s.candidates_refined, 1, 1'000'000);
}

void bindHandEye(MapReader& r, HandEyeSettings& s) {
  r.known({"min_pair_rotation_deg", "max_pair_rotation_deg", "max_pairs", "eps_times_translation",
           "huber_rotation_deg", "huber_translation_m", "max_iterations", "min_axis_spread"});
  r.number("min_pair_rotation_deg", s.min_pair_rotation_deg, 0.0, 180.0);
  r.number("max_pair_rotation_deg", s.max_pair_rotation_deg, 0.0, 180.0, true);
  sizeField(r, "max_pairs", s.max_pairs, 2, 100'000'000);
  r.number("eps_times_translation", s.eps_times_translation, 0.0, HUGE_VAL, true);
  r.number("huber_rotation_deg", s.huber_rotation_deg, 0.0, 180.0, true);
  r.number("huber_translation_m", s.huber_translation_m, 0.0, 1e4, true);
  integerField(r, "max_iterations", s.max_iterations, 1, 1'000'000);
  r.number("min_axis_spread", s.min_axis_spread, 0.0, 1.0);
}

void bindInitialGuess(MapReader& r, InitialGuessSettings& s) {
  r.known({"odometry", "hand_eye", "overlap_keyframes", "overlap_icp", "base_map_voxel_m", "axis_search_step_deg", "axis_search_skip_ratio",
           "max_rig_extent_m", "max_hand_eye_rotation_rms_deg", "normal_search_step_deg", "normal_search_keyframes",
           "normal_search_cell_deg", "normal_search_candidates", "normal_search_separation_deg",
           "overlap_max_rotation_deg", "overlap_max_translation_m", "static_search_radius_deg",
           "static_search_step_deg", "static_search_candidates", "static_fine_share_margin",
           "static_candidate_iterations", "static_refine_candidates", "static_score_distance_m"});
  section(r, "odometry", s.odometry, bindOdometry);
  section(r, "hand_eye", s.hand_eye, bindHandEye);
  integerField(r, "overlap_keyframes", s.overlap_keyframes, 1, 1'000'000);
  section(r, "overlap_icp", s.overlap_icp, bindIcp);
  r.number("base_map_voxel_m", s.base_map_voxel_m, 0.0, 1e4, true);
  r.number("axis_search_step_deg", s.axis_search_step_deg, 0.0, 180.0, true);
  r.number("axis_search_skip_ratio", s.axis_search_skip_ratio, 0.0, 1e6);
  r.number("max_rig_extent_m", s.max_rig_extent_m, 0.0, 1e4, true);
  r.number("max_hand_eye_rotation_rms_deg", s.max_hand_eye_rotation_rms_deg, 0.0, 180.0, true);
  r.number("normal_search_step_deg", s.normal_search_step_deg, 0.0, 180.0, true);
  integerField(r, "normal_search_keyframes", s.normal_search_keyframes, 1, 1'000'000);
  r.number("normal_search_cell_deg", s.normal_search_cell_deg, 0.0, 180.0, true);
  integerField(r, "normal_search_candidates", s.normal_search_candidates, 1, 1'000'000);
  r.number("normal_search_separation_deg", s.normal_search_separation_deg, 0.0, 180.0);
  r.number("overlap_max_rotation_deg", s.overlap_max_rotation_deg, 0.0, 180.0, true);
  r.number("overlap_max_translation_m", s.overlap_max_translation_m, 0.0, 1e4, true);
  r.number("static_search_radius_deg", s.static_search_radius_deg, 0.0, 180.0, true);
  r.number("static_search_step_deg", s.static_search_step_deg, 0.0, 180.0, true);
  integerField(r, "static_search_candidates", s.static_search_candidates, 1, 1'000'000);
  r.number("static_fine_share_margin", s.static_fine_share_margin, 0.0, 1.0);
  integerField(r, "static_candidate_iterations", s.static_candidate_iterations, 1, 1'000'000);
  integerField(r, "static_refine_candidates", s.static_refine_candidates, 1, 1'000'000);
  r.number("static_score_distance_m", s.static_score_distance_m, 0.0, 1e4, true);
}

void bindTrajectory(MapReader& r, RigOdometrySettings& s) {
  r.known({"odometry", "min_base_inlier_share", "min_rig_inlier_share", "search_yaw_deg", "turn_direction",
           "max_pair_dt_s", "max_scan_stride"});
  section(r, "odometry", s.odometry, bindOdometry);
  r.number("min_base_inlier_share", s.min_base_inlier_share, 0.0, 1.0);
  r.number("min_rig_inlier_share", s.min_rig_inlier_share, 0.0, 1.0);
  list(r, "search_yaw_deg", s.search_yaw_deg, [&](const YAML::Node& n, const std::string& path) {
    const double v = r.asNumber(n, path);
    if (v < -180.0 || v > 180.0) r.fail(n, "expected a value in [-180, 180], found " + n.Scalar(), path);
    return v;
  });
  integerField(r, "turn_direction", s.turn_direction, -1, 1);
  r.number("max_pair_dt_s", s.max_pair_dt_s, 0.0, 1e4, true);
  integerField(r, "max_scan_stride", s.max_scan_stride, 1, 1'000'000);
}

void bindCovariance(MapReader& r, CovarianceSettings& s) {
  r.known({"max_stddev_rotation_deg", "max_stddev_translation_m", "relative_eigen_floor"});
  r.number("max_stddev_rotation_deg", s.max_stddev_rotation_deg, 0.0, 180.0, true);
  r.number("max_stddev_translation_m", s.max_stddev_translation_m, 0.0, 1e4, true);
  r.number("relative_eigen_floor", s.relative_eigen_floor, 0.0, 1.0);
}

void bindUncertainty(MapReader& r, UncertaintySettings& s) {
  r.known({"enabled", "jackknife_blocks", "grid_shifts", "root_size_factors", "consider_range_offset_m",
           "consider_range_scale", "consider_elevation_deg", "consider_azimuth_deg", "resolve_iterations"});
  r.boolean("enabled", s.enabled);
  integerField(r, "jackknife_blocks", s.jackknife_blocks, 0, 1000);
  const auto number = [&](const YAML::Node& n, const std::string& path) { return r.asNumber(n, path); };
  list(r, "grid_shifts", s.grid_shifts, number);
  list(r, "root_size_factors", s.root_size_factors, number);
  r.number("consider_range_offset_m", s.consider_range_offset_m, 0.0, 10.0);
  r.number("consider_range_scale", s.consider_range_scale, 0.0, 1.0);
  r.number("consider_elevation_deg", s.consider_elevation_deg, 0.0, 10.0);
  r.number("consider_azimuth_deg", s.consider_azimuth_deg, 0.0, 10.0);
  integerField(r, "resolve_iterations", s.resolve_iterations, 1, 1000);
}

void bindCheck(MapReader& r, CheckThresholds& s) {
  r.known({"min_rotation_deg", "min_covisible_features", "min_planes"});
  r.number("min_rotation_deg", s.min_rotation_deg, 0.0, 1e4);
  integerField(r, "min_covisible_features", s.min_covisible_features, 0, 100'000'000);
  integerField(r, "min_planes", s.min_planes, 0, 100'000'000);
}

// dumpConfig of the calibrate sections: block maps, `indent` spaces deep.
std::string pad(int indent) { return std::string(static_cast<std::size_t>(indent), ' '); }
std::string numList(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v[i]);
  return s + "]";
}

void dumpIcp(std::ostringstream& o, const IcpSettings& s, int in) {
  const std::string p = pad(in);
  o << p << "method: " << nameOf(s.method, kIcpMethodNames) << "\n"
    << p << "kernel: " << nameOf(s.kernel, kIcpKernelNames) << "\n"
    << p << "max_iterations: " << s.max_iterations << "\n"
    << p << "max_correspondence_distance_m: " << num(s.max_correspondence_distance_m) << "\n"
    << p << "gate_rmse_factor: " << num(s.gate_rmse_factor) << "\n"
    << p << "min_correspondence_distance_m: " << num(s.min_correspondence_distance_m) << "\n"
    << p << "huber_delta_m: " << num(s.huber_delta_m) << "\n"
    << p << "trimmed_fraction: " << num(s.trimmed_fraction) << "\n"
    << p << "normal_neighbors: " << s.normal_neighbors << "\n"
    << p << "source_voxel_m: " << num(s.source_voxel_m) << "\n"
    << p << "convergence_rotation_rad: " << num(s.convergence_rotation_rad) << "\n"
    << p << "convergence_translation_m: " << num(s.convergence_translation_m) << "\n"
    << p << "min_correspondences: " << s.min_correspondences << "\n";
}

void dumpOdometry(std::ostringstream& o, const OdometrySettings& s, int in) {
  const std::string p = pad(in);
  o << p << "icp:\n";
  dumpIcp(o, s.icp, in + 2);
  o << p << "map_voxel_m: " << num(s.map_voxel_m) << "\n"
    << p << "step_angle_tolerance_deg: " << num(s.step_angle_tolerance_deg) << "\n"
    << p << "min_inlier_share: " << num(s.min_inlier_share) << "\n"
    << p << "candidate_iterations: " << s.candidate_iterations << "\n"
    << p << "candidates_refined: " << s.candidates_refined << "\n";
}

}  // namespace

void bindCalibrateSections(MapReader& r, Config& c) {
  section(r, "solver", c.solver, bindSolver);
  section(r, "association", c.association, bindAssociation);
  section(r, "initial_guess", c.initial_guess, bindInitialGuess);
  section(r, "trajectory", c.trajectory, bindTrajectory);
  section(r, "covariance", c.covariance, bindCovariance);
  section(r, "uncertainty", c.uncertainty, bindUncertainty);
  section(r, "check", c.check, bindCheck);
}

void dumpCalibrateSections(std::ostringstream& o, const Config& c) {
  const ScheduleSettings& sv = c.solver;
  const LmSettings& lm = sv.stage.lm;
  o << "solver:\n  rounds: " << sv.rounds << "\n  stages: [";
  for (std::size_t i = 0; i < sv.stages.size(); ++i) o << (i ? ", " : "") << nameOf(sv.stages[i], kStageNames);
  o << "]\n  lm:\n    max_iterations: " << lm.max_iterations << "\n    initial_damping: " << num(lm.initial_damping)
    << "\n    damping: " << nameOf(lm.damping, kDampingNames) << "\n    diagonal_floor: " << num(lm.diagonal_floor)
    << "\n    max_damping: " << num(lm.max_damping) << "\n    step_tolerance_rad: " << num(lm.step_tolerance_rad)
    << "\n    step_tolerance_m: " << num(lm.step_tolerance_m)
    << "\n    relative_cost_tolerance: " << num(lm.relative_cost_tolerance) << "\n  robust:\n    kernel: "
    << nameOf(sv.stage.robust.kernel, kRobustNames) << "\n    scale: " << num(sv.stage.robust.scale)
    << "\n  pose_stage_max_stddev_deg: " << num(degreesOf(sv.stage.pose_stage_max_stddev_rad))
    << "\n  pose_stage_max_stddev_m: " << num(sv.stage.pose_stage_max_stddev_m) << "\n";

  const VoxelSettings& a = c.association;
  o << "association:\n  root_voxel_size_m: " << num(a.root_voxel_size_m) << "\n  max_depth: " << a.max_depth
    << "\n  plane_threshold: " << num(a.plane_threshold) << "\n  line_floor: " << num(a.line_floor)
    << "\n  outlier_sigma: " << num(a.outlier_sigma) << "\n  outlier_iterations: " << a.outlier_iterations
    << "\n  min_points: " << a.min_points << "\n  min_scans: " << a.min_scans
    << "\n  edge_features: " << (a.edge_features ? "true" : "false")
    << "\n  grid_reuse_tolerance_m: " << num(a.grid_reuse_tolerance_m) << "\n  schedule:";
  if (a.schedule.empty()) o << " []";
  o << "\n";
  for (const AssociationRound& r : a.schedule)
    o << "    - {root_voxel_size_m: " << num(r.root_voxel_size_m) << ", plane_threshold: " << num(r.plane_threshold)
      << "}\n";

  const InitialGuessSettings& g = c.initial_guess;
  const HandEyeSettings& h = g.hand_eye;
  o << "initial_guess:\n  odometry:\n";
  dumpOdometry(o, g.odometry, 4);
  o << "  hand_eye:\n    min_pair_rotation_deg: " << num(h.min_pair_rotation_deg)
    << "\n    max_pair_rotation_deg: " << num(h.max_pair_rotation_deg) << "\n    max_pairs: " << h.max_pairs
    << "\n    eps_times_translation: " << num(h.eps_times_translation)
    << "\n    huber_rotation_deg: " << num(h.huber_rotation_deg) << "\n    huber_translation_m: "
    << num(h.huber_translation_m) << "\n    max_iterations: " << h.max_iterations
    << "\n    min_axis_spread: " << num(h.min_axis_spread) << "\n  overlap_keyframes: " << g.overlap_keyframes
    << "\n  overlap_icp:\n";
  dumpIcp(o, g.overlap_icp, 4);
  o << "  base_map_voxel_m: " << num(g.base_map_voxel_m) << "\n  axis_search_step_deg: " << num(g.axis_search_step_deg)
    << "\n  axis_search_skip_ratio: " << num(g.axis_search_skip_ratio)
    << "\n  max_rig_extent_m: " << num(g.max_rig_extent_m)
    << "\n  max_hand_eye_rotation_rms_deg: " << num(g.max_hand_eye_rotation_rms_deg)
    << "\n  normal_search_step_deg: " << num(g.normal_search_step_deg)
    << "\n  normal_search_keyframes: " << g.normal_search_keyframes
    << "\n  normal_search_cell_deg: " << num(g.normal_search_cell_deg)
    << "\n  normal_search_candidates: " << g.normal_search_candidates
    << "\n  normal_search_separation_deg: " << num(g.normal_search_separation_deg)
    << "\n  overlap_max_rotation_deg: " << num(g.overlap_max_rotation_deg)
    << "\n  overlap_max_translation_m: " << num(g.overlap_max_translation_m)
    << "\n  static_search_radius_deg: " << num(g.static_search_radius_deg)
    << "\n  static_search_step_deg: " << num(g.static_search_step_deg)
    << "\n  static_search_candidates: " << g.static_search_candidates
    << "\n  static_fine_share_margin: " << num(g.static_fine_share_margin)
    << "\n  static_candidate_iterations: " << g.static_candidate_iterations
    << "\n  static_refine_candidates: " << g.static_refine_candidates
    << "\n  static_score_distance_m: " << num(g.static_score_distance_m) << "\n";

  const RigOdometrySettings& t = c.trajectory;
  o << "trajectory:\n  odometry:\n";
  dumpOdometry(o, t.odometry, 4);
  o << "  min_base_inlier_share: " << num(t.min_base_inlier_share)
    << "\n  min_rig_inlier_share: " << num(t.min_rig_inlier_share) << "\n  search_yaw_deg: " << numList(t.search_yaw_deg)
    << "\n  turn_direction: " << t.turn_direction << "\n  max_pair_dt_s: " << num(t.max_pair_dt_s)
    << "\n  max_scan_stride: " << t.max_scan_stride << "\n";

  o << "covariance:\n  max_stddev_rotation_deg: " << num(c.covariance.max_stddev_rotation_deg)
    << "\n  max_stddev_translation_m: " << num(c.covariance.max_stddev_translation_m)
    << "\n  relative_eigen_floor: " << num(c.covariance.relative_eigen_floor) << "\n";

  const UncertaintySettings& u = c.uncertainty;
  o << "uncertainty:\n  enabled: " << (u.enabled ? "true" : "false") << "\n  jackknife_blocks: " << u.jackknife_blocks
    << "\n  grid_shifts: " << numList(u.grid_shifts) << "\n  root_size_factors: " << numList(u.root_size_factors)
    << "\n  consider_range_offset_m: " << num(u.consider_range_offset_m)
    << "\n  consider_range_scale: " << num(u.consider_range_scale)
    << "\n  consider_elevation_deg: " << num(u.consider_elevation_deg)
    << "\n  consider_azimuth_deg: " << num(u.consider_azimuth_deg)
    << "\n  resolve_iterations: " << u.resolve_iterations << "\n";

  o << "check:\n  min_rotation_deg: " << num(c.check.min_rotation_deg)
    << "\n  min_covisible_features: " << c.check.min_covisible_features
    << "\n  min_planes: " << c.check.min_planes << "\n";
}

}  // namespace rigcal::config_detail

// Settings of the automatic initial guess (pipeline/initial_guess.h, docs/initial-guess.md): the
// scan-to-map odometry, the hand-eye solve, the candidate searches, and the rig odometry of the
// initial base trajectory (pipeline/rig_odometry.h). Plain structs with in-class defaults.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "rigcal/core/se3.h"
#include "rigcal/core/settings/icp_settings.h"

namespace rigcal {

struct OdometrySettings {
  /// ICP of each scan to the map (point-to-plane, shrinking gate).
  IcpSettings icp = [] {
    IcpSettings s;
    s.method = IcpMethod::kPointToPlane;
    s.max_correspondence_distance_m = 1.0;
    s.gate_rmse_factor = 3.0;
    s.min_correspondence_distance_m = 0.1;
    s.source_voxel_m = 0.1;
    s.max_iterations = 50;
    return s;
  }();
  double map_voxel_m = 0.1;  ///< voxel size of the accumulated map [m]
  /// Extra initial guesses for the step to scan 1, as motions of the scan frame relative to scan 0
  /// (T_0_1). Empty: identity only. Later steps use the constant-velocity prediction and the
  /// previous pose. The candidate with the largest inlier share (then lowest rmse) wins.
  std::vector<SE3> first_step_candidates;
  /// Expected rotation angle of each step i-1 -> i (entry i; empty = no check) [rad]. A lidar on
  /// the rig turns by exactly the base's angle (A X = X B makes R_A and R_B conjugate), so a step
  /// whose angle differs by more than step_angle_tolerance_deg is a wrong ICP minimum; then the
  /// first_step_candidates (applied to the previous pose) are tried as well, and when none turns
  /// by the expected angle either, the odometry slipped there and the run ends
  /// (OdometryResult::slipped).
  std::vector<double> expected_step_angle_rad;
  double step_angle_tolerance_deg = 1.5;  ///< [deg]
  /// An ICP step whose inliers are below this share of the downsampled scan is a failure [-].
  double min_inlier_share = 0.0;
  /// Candidates are first each run this many iterations on a >= 0.3 m voxel subsample; the best
  /// candidates_refined of them (consistent angle first, then inlier share) get the full ICP.
  int candidate_iterations = 8;  ///< [iterations]
  int candidates_refined = 4;    ///< [candidates]
  /// Keyframe-only registration: after scan 1 the next scan registered is the furthest one, at
  /// most max_stride scans on, whose constant-velocity prediction from the last registered scan
  /// turns by at most stride_angle_deg and travels at most stride_distance_m; the scans between
  /// are skipped (their poses follow by interpolation). A strided step that fails is retried on
  /// the next scan. 1 = every scan. initialTrajectory sets them from RigOdometrySettings::
  /// max_scan_stride and the keyframe settings (no YAML keys of their own) [scans], [deg], [m].
  int max_stride = 1;
  double stride_angle_deg = 10.0;
  double stride_distance_m = 0.5;
  /// True when every field is in range; else false with the field and the value in *why.
  bool isValid(std::string* why = nullptr) const;
};

struct HandEyeSettings {
  double min_pair_rotation_deg = 3.0;     ///< pairs with a smaller base rotation are not used [deg]
  double max_pair_rotation_deg = 120.0;   ///< ... nor with a larger one (odometry drift) [deg]
  std::size_t max_pairs = 400;            ///< pairs kept, evenly spread over (i, j) [pairs]
  /// eps of eq. 48 is this divided by the largest motion translation: eps |t| <= this [-].
  double eps_times_translation = 0.05;
  double huber_rotation_deg = 0.5;        ///< Huber threshold of the rotation residual [deg]
  double huber_translation_m = 0.02;      ///< Huber threshold of the translation residual [m]
  int max_iterations = 100;               ///< Ceres iterations [iterations]
  /// Rotation axes of the pairs closer than this to one line (smallest / largest eigenvalue of
  /// sum a a^T, a the unit axis) leave the rotation about that line and the translation along it
  /// unobservable; reported as degenerate [-].
  double min_axis_spread = 1e-4;
  /// True when every field is in range; else false with the field and the value in *why.
  bool isValid(std::string* why = nullptr) const;
};

struct InitialGuessSettings {
  OdometrySettings odometry;
  HandEyeSettings hand_eye;
  /// Overlap ICP: each of up to this many keyframe scans of the lidar is registered to the base
  /// map; the extrinsic is the robust (component-wise median) mean of the per-scan results [scans].
  int overlap_keyframes = 12;
  IcpSettings overlap_icp = [] {
    IcpSettings s;
    s.method = IcpMethod::kPointToPlane;
    s.max_correspondence_distance_m = 0.5;
    s.gate_rmse_factor = 3.0;
    s.min_correspondence_distance_m = 0.1;
    s.source_voxel_m = 0.1;
    s.max_iterations = 40;
    return s;
  }();
  double base_map_voxel_m = 0.1;  ///< voxel of the base map for the overlap ICP [m]
  /// Sweep captures: candidates R_a(phi) R_0 about the sweep axis every this many degrees, beside
  /// the hand-eye result, scored against the base map [deg].
  double axis_search_step_deg = 10.0;
  /// The circle is not scored when the hand-eye did not slip and every circle candidate at least
  /// one step from the hand-eye result leaves at least this many times the hand-eye's translation
  /// residual (the motions fix the rotation about the axis); 0 always scores it [-].
  double axis_search_skip_ratio = 3.0;
  /// The largest lever arm expected on a rig: a candidate's hand-eye translation longer than this
  /// is replaced by zero; half of it is the first gate of the candidates' overlap fit once the
  /// odometry slipped (their translation starts at zero) [m].
  double max_rig_extent_m = 4.0;
  /// A refined hand-eye rotation residual above this means the lidar's odometry slipped; then
  /// rotations from a search over SO(3) matching surface normals to the base map's join the
  /// candidates: a cubic grid of normal_search_step_deg, normals of normal_search_keyframes
  /// scans, lat-long direction cells of normal_search_cell_deg, the best normal_search_candidates
  /// at least normal_search_separation_deg apart [deg], [scans], [deg], [candidates], [deg].
  double max_hand_eye_rotation_rms_deg = 1.0;
  double normal_search_step_deg = 8.0;
  int normal_search_keyframes = 6;
  double normal_search_cell_deg = 3.0;
  int normal_search_candidates = 40;
  double normal_search_separation_deg = 15.0;
  /// The final overlap ICP moving the search winner by more than this is discarded [deg], [m].
  double overlap_max_rotation_deg = 10.0;
  double overlap_max_translation_m = 0.5;
  /// Static search: rotations Exp(v) R_0 for v on a cubic grid of static_search_step_deg inside a
  /// ball of static_search_radius_deg about the given guess (180 deg without one) are scored by
  /// the surface-normal direction agreement with the base scan (translation-free, cells of
  /// normal_search_cell_deg); the static_search_candidates best local maxima at least
  /// normal_search_separation_deg apart (and the guess itself) go on to the overlap fits [deg],
  /// [deg], [candidates].
  double static_search_radius_deg = 60.0;
  double static_search_step_deg = 5.0;
  int static_search_candidates = 24;
  /// After the coarse refinement only the candidates within this share of the best get the
  /// fine fit [-].
  double static_fine_share_margin = 0.05;
  /// Candidate search (static rotations, the sweep-axis circle and the surface-normal rotations
  /// alike): ICP iterations of the candidates that survive the successive halving (every candidate
  /// takes 1, then the better half by share goes on to 2, 4, ... in all), best candidates refined,
  /// inlier distance of the candidate score.
  int static_candidate_iterations = 8;  ///< [iterations]
  int static_refine_candidates = 5;     ///< [candidates]
  double static_score_distance_m = 0.3; ///< [m]
  /// True when every field is in range; else false with the field and the value in *why.
  bool isValid(std::string* why = nullptr) const;
};

struct RigOdometrySettings {
  /// Scan-to-map ICP of both odometries (initial_guess.h defaults: point-to-plane, 1 m gate
  /// shrinking to 3 x rmse, at least 0.1 m, 0.1 m voxels).
  OdometrySettings odometry;
  /// A base-only step registering less than this share of its (downsampled) points is not
  /// connected to the map: the base odometry is rejected and the rig odometry runs [-].
  double min_base_inlier_share = 0.5;
  /// The rig odometry fails on a step below this share (after the search) [-].
  double min_rig_inlier_share = 0.3;
  /// Where the constant-velocity prediction and the previous pose register less than half of a
  /// merged scan (an irregular stop, a gap), rotations by these angles about the base z axis
  /// applied to the previous pose are tried as well; the largest inlier share wins [deg].
  /// Every 5 deg: from a candidate 2.5 deg off, points at 30 m start 1.3 m off, about the ICP's
  /// 1 m gate; at 10 deg the 45 deg gap of the gap capture was missed.
  std::vector<double> search_yaw_deg = [] {
    std::vector<double> v;
    for (int a = -120; a <= 120; a += 5)
      if (a != 0) v.push_back(a);
    return v;
  }();
  /// +1 / -1: the sweep turns one way about the base z axis, so only search_yaw_deg of that sign
  /// are tried; 0: both. initialTrajectory sets it from the base-only run (turnDirection), whose step rotations
  /// are good even where its translations slide (narrow field: one facade and the ground). Across
  /// a gap a backward candidate lays the scan inside the mapped sector, where the ground alone
  /// matches about as many points as the true, half-overlapping placement [-].
  int turn_direction = 0;
  /// Another lidar's scan joins a base scan when their stamps differ by at most this, and by at
  /// most half the smallest base scan spacing [s].
  double max_pair_dt_s = 0.5;
  /// Keyframe-only trajectory: both odometries register only about one scan per keyframe spacing
  /// (keyframes.angle_deg / distance_m by the constant-velocity prediction), at most this many
  /// scans apart; the poses of the scans between are interpolated on SE(3). 1 registers every
  /// scan; stop-and-go keyframes (keyframes.stop_and_go) always register every scan [scans].
  int max_scan_stride = 10;
  /// True when every field is in range; else false with the field and the value in *why.
  bool isValid(std::string* why = nullptr) const;
};


}  // namespace rigcal

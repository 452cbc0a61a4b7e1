// Automatic initial extrinsics (DESIGN.md "Initial guess"; issue 7 item 5; docs/initial-guess.md).
//
// Sweep captures: every lidar gets its own scan-to-map odometry over its keyframe scans (the same
// code that builds the base trajectory), the relative motions A (base) and B (lidar) give the
// hand-eye equation A X = X B for X = T_B_L, solved in closed form (rotation through the
// SE(3) -> SO(4) map of nd-rigid-registration-cayley-covariance.md eq. 48-51, translation by
// linear least squares), refined by robust nonlinear least squares (Ceres, Huber); then the
// hand-eye result and the rotations about the sweep axis (which the motions of a turntable fix
// only weakly) are scored by fitting the lidar's keyframe scans to the base map, and the best is
// finished by a short ICP against the base map.
// Static captures (one keyframe): a coarse search over rotations around the given guess (or over
// all of SO(3)), each candidate scored by a short ICP against the base scan, then a full ICP.
//
// Frames: T_W_B(j) base poses, X = T_B_L (DESIGN.md). Units: metres, radians inside.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "rigcal/core/scan.h"
#include "rigcal/core/se3.h"
#include "rigcal/io/config.h"
#include "rigcal/pipeline/capture.h"
#include "rigcal/pipeline/icp.h"

namespace rigcal {

// ---------------------------------------------------------------------------------------------
// Scan-to-map odometry (shared by the base trajectory of readCapture and the per-lidar odometry).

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
  /// first_step_candidates (applied to the previous pose) are tried as well.
  std::vector<double> expected_step_angle_rad;
  double step_angle_tolerance_deg = 1.5;  ///< [deg]
  /// An ICP step whose inliers are below this share of the downsampled scan is a failure [-].
  double min_inlier_share = 0.0;
  /// Candidates are first each run this many iterations on a >= 0.3 m voxel subsample; the best
  /// candidates_refined of them (consistent angle first, then inlier share) get the full ICP.
  int candidate_iterations = 8;  ///< [iterations]
  int candidates_refined = 4;    ///< [candidates]
};

struct OdometryResult {
  bool ok = false;
  std::vector<SE3> T_0_i;              ///< pose of each scan in the frame of scan 0
  std::vector<double> rmse_m;          ///< ICP rmse of each step (0 for scan 0) [m]
  std::vector<double> inlier_share;    ///< inliers / downsampled points per step (1 for scan 0) [-]
  int failed_scan = -1;                ///< first scan whose ICP failed (ok == false)
  std::string message;
};

/// Scan-to-map point-to-plane ICP: T_0_0 = I, each next scan registered to the voxelised map of
/// all previous ones. Never throws; a failed step ends the run with ok = false.
OdometryResult scanToMapOdometry(const std::vector<Scan>& scans, const OdometrySettings& settings = {},
                                 const LogFn& log = {}, const std::string& label = "odometry");

// ---------------------------------------------------------------------------------------------
// Hand-eye A X = X B.

struct MotionPair {
  SE3 A;  ///< base motion T_B(i)_B(j) = T_W_B(i)^-1 T_W_B(j)
  SE3 B;  ///< lidar motion T_L(i)_L(j) from the lidar's own odometry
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
};

enum class HandEyeStatus { kOk, kTooFewPairs, kDegenerate, kFailed };
const char* toString(HandEyeStatus status);

struct HandEyeResult {
  HandEyeStatus status = HandEyeStatus::kFailed;
  SE3 X = SE3::Identity();                 ///< T_B_L
  SE3 X_closed_form = SE3::Identity();     ///< before the Ceres refinement
  int pairs = 0;                           ///< pairs used
  double rotation_rms_deg = 0.0;           ///< RMS angle of R_A R_X (R_X R_B)^T over the pairs [deg]
  double translation_rms_m = 0.0;          ///< RMS of (R_A - I) t_X + t_A - R_X t_B [m]
  double axis_spread = 0.0;                ///< smallest / largest eigenvalue of sum a a^T [-]
  std::string message;
};

/// Keeps the pairs of keyframe poses (i < j) with a usable base rotation. A: base poses per
/// keyframe, B: lidar odometry poses per keyframe (same length; nullopt = not available).
std::vector<MotionPair> motionPairs(const std::vector<SE3>& T_W_B, const std::vector<std::optional<SE3>>& T_0_L,
                                    const HandEyeSettings& settings = {});

/// Closed form: rotation from the SO(4) images F(A), F(B) of eq. 48 (the linear null space of
/// F(A) Y - Y F(B) over all pairs, orthonormalised by eq. 49-51 and mapped back), then the
/// translation by linear least squares on (R_A - I) t_X = R_X t_B - t_A.
HandEyeResult solveHandEye(const std::vector<MotionPair>& pairs, const HandEyeSettings& settings = {});

/// Robust refinement of X over all pairs (Ceres, Huber on both residuals), from `initial`.
HandEyeResult refineHandEye(const std::vector<MotionPair>& pairs, const SE3& initial,
                            const HandEyeSettings& settings = {});

// ---------------------------------------------------------------------------------------------
// The whole initial guess of one lidar.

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
  /// Static search: candidate rotations Exp(v) R_0 for v on a cubic grid of this step inside a
  /// ball of this radius about the given guess (radius 180 deg without one) [deg].
  double static_search_radius_deg = 60.0;
  double static_search_step_deg = 15.0;
  /// Candidate search (static rotations and the sweep-axis circle alike): ICP iterations per
  /// candidate, best candidates refined, inlier distance of the candidate score.
  int static_candidate_iterations = 8;  ///< [iterations]
  int static_refine_candidates = 5;     ///< [candidates]
  double static_score_distance_m = 0.3; ///< [m]
};

struct LidarInitialGuess {
  std::string name;
  bool ok = false;
  SE3 T_B_L = SE3::Identity();
  std::string method;              ///< "hand-eye + overlap ICP", "static search + ICP", ...
  HandEyeResult hand_eye;          ///< sweep captures
  int odometry_scans = 0;          ///< lidar scans its odometry registered
  double overlap_rmse_m = 0.0;     ///< median ICP rmse against the base map [m]
  int overlap_scans = 0;           ///< scans whose overlap ICP was accepted
  double score = 0.0;              ///< static: inlier share of the winning candidate [-]
  std::string message;
};

/// Estimates T_B_L of lidar k (k >= 1) of the capture. `prior` is the config's guess (used as the
/// centre of the static search; ignored by the sweep hand-eye). Never throws; ok = false with the
/// reason in message when it cannot.
LidarInitialGuess estimateInitialExtrinsic(const Capture& capture, int k, const std::optional<SE3>& prior,
                                           const InitialGuessSettings& settings = {}, const LogFn& log = {});

/// The initial T_B_L of every lidar of the capture (capture order, the base's the identity): the
/// config's guess on sweep captures; the automatic estimate for `auto` and on static (single
/// keyframe) captures, where a CAD guess can be tens of degrees off and centres the search.
/// `details` (optional) receives one entry per lidar that was estimated. Throws rigcal::Error
/// (kData) naming the lidar when an automatic estimate fails.
std::vector<SE3> initialExtrinsics(const Config& config, const Capture& capture, const InitialGuessSettings& settings,
                                   const LogFn& log = {}, std::vector<LidarInitialGuess>* details = nullptr);

}  // namespace rigcal

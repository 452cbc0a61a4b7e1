// Automatic initial extrinsics (DESIGN.md "Initial guess"; docs/initial-guess.md).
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
#include "rigcal/core/calibrate_settings.h"
#include "rigcal/core/se3.h"
#include "rigcal/pipeline/capture.h"
#include "rigcal/pipeline/icp.h"

namespace rigcal {

// ---------------------------------------------------------------------------------------------
// Scan-to-map odometry (shared by the base trajectory of keyframeCapture and the per-lidar odometry).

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
LidarInitialGuess estimateInitialExtrinsic(const KeyframedCapture& capture, int k, const std::optional<SE3>& prior,
                                           const InitialGuessSettings& settings = {}, const LogFn& log = {});

/// The initial T_B_L of every lidar of the capture (capture order, the base's the identity): the
/// capture's guess on sweep captures; the automatic estimate for `auto` and on static (single
/// keyframe) captures, where a CAD guess can be tens of degrees off and centres the search.
/// `details` (optional) receives one entry per lidar that was estimated. Throws rigcal::Error
/// (kData) naming the lidar when an automatic estimate fails.
std::vector<SE3> initialExtrinsics(const KeyframedCapture& capture, const InitialGuessSettings& settings,
                                   const LogFn& log = {}, std::vector<LidarInitialGuess>* details = nullptr);

}  // namespace rigcal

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
// The parts, one file each: scan-to-map odometry (scan_to_map_odometry.h), the closed-form
// hand-eye (rigcal/core/registration/hand_eye.h) and its Ceres refinement (hand_eye_refine.h),
// the overlap fit against the base map (overlap_fit.h), the candidate searches
// (candidate_search.h); this header is the orchestration.
//
// Frames: T_W_B(j) base poses, X = T_B_L (DESIGN.md). Units: metres, radians inside.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "rigcal/core/calibrate_settings.h"
#include "rigcal/core/calibration_result.h"
#include "rigcal/core/registration/hand_eye.h"
#include "rigcal/core/scan.h"
#include "rigcal/core/se3.h"
#include "rigcal/pipeline/capture.h"
#include "rigcal/pipeline/hand_eye_refine.h"
#include "rigcal/pipeline/icp.h"
#include "rigcal/pipeline/scan_to_map_odometry.h"

namespace rigcal {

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
  /// Wall time of each part, in run order [s]: "base map", then on sweeps "odometry",
  /// "hand-eye", and on both "rotation candidates" (generating them), "candidate scoring" (their
  /// overlap fits), on sweeps "overlap ICP" (the final fit).
  std::vector<StageTiming> timing;
};

/// Estimates T_B_L of lidar k (k >= 1) of the capture. `prior` is the config's guess (used as the
/// centre of the static search; ignored by the sweep hand-eye). Never throws; ok = false with the
/// reason in message when it cannot. The candidate searches run on num_threads threads; the
/// result does not depend on the count.
LidarInitialGuess estimateInitialExtrinsic(const KeyframedCapture& capture, int k, const std::optional<SE3>& prior,
                                           const InitialGuessSettings& settings = {}, const LogFn& log = {},
                                           int num_threads = 1);

/// The initial T_B_L of every lidar of the capture (capture order, the base's the identity): the
/// capture's guess on sweep captures; the automatic estimate for `auto` and on static (single
/// keyframe) captures, where a CAD guess can be tens of degrees off and centres the search.
/// `details` (optional) receives one entry per lidar that was estimated (the first one's timing
/// starts with the "base map" they share). The estimated lidars run side by side, num_threads
/// split between them; the result does not depend on the count. Throws rigcal::Error (kData)
/// naming the first lidar (capture order) whose automatic estimate fails.
std::vector<SE3> initialExtrinsics(const KeyframedCapture& capture, const InitialGuessSettings& settings,
                                   const LogFn& log = {}, std::vector<LidarInitialGuess>* details = nullptr,
                                   int num_threads = 1);

}  // namespace rigcal

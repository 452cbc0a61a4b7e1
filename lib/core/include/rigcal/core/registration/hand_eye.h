// Closed-form hand-eye A X = X B (DESIGN.md "Initial guess"; docs/initial-guess.md): the rotation
// through the SE(3) -> SO(4) map of nd-rigid-registration-cayley-covariance.md eq. 48-51 (with the
// SO(3) rotation-only solution as its yardstick), the translation by linear least squares. Eigen
// only; the robust (Ceres) refinement is pipeline's (rigcal/pipeline/hand_eye_refine.h).
//
// Frames: T_W_B(j) base poses, X = T_B_L (DESIGN.md). Units: metres, radians inside.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "rigcal/core/se3.h"
#include "rigcal/core/settings/initial_guess_settings.h"

namespace rigcal {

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

/// Translation of A X = X B for a known R_X: (R_A - I) t_X = R_X t_B - t_A by linear least
/// squares, with a weak pull (ridge, kHandEyeTranslationRidge of the normal matrix's trace)
/// toward t_prior for the direction the rotation axes leave free.
Vec3 handEyeTranslation(const std::vector<MotionPair>& pairs, const Mat3& R_X, const Vec3& t_prior);

/// Fills result->rotation_rms_deg and translation_rms_m for result->X over the pairs.
void handEyeResiduals(const std::vector<MotionPair>& pairs, HandEyeResult* result);

/// Smallest / largest eigenvalue of sum a a^T over the unit rotation axes a of the base motions
/// (0 without rotation): near 0 when every motion turns about one line [-].
double motionAxisSpread(const std::vector<MotionPair>& pairs);

}  // namespace rigcal

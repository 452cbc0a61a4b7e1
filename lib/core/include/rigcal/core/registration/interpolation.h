// Covariance-preserving interpolation between two SE(3) poses at a stamp between theirs
// (Cayley paper section III-C, eq. 48-54), for scans of unsynchronised lidars and deskewing.
//
// Poses are T_W_B style transforms; covariances are 6x6 in DESIGN.md's tangent
// d = [rotation; translation] (rad, m) with T_true = T [+] d, [+] = (Exp(d_r) R, Exp(d_r) t + d_t).
#pragma once

#include "rigcal/core/registration/rigid3.h"
#include "rigcal/core/se3.h"

namespace rigcal::registration {

enum class InterpolationMethod {
  /// T_a Exp(s Log(T_a^-1 T_b)): exact for a constant-velocity screw motion. Default.
  kGeodesic,
  /// The paper's scheme: X = F(T) in SO(4) (eq. 48-51), X(s) = argmax tr(X [rho X_a + (1-rho) X_b]^T)
  /// (eq. 52-54, solved by the Cayley registration), back through F^-1. Exact at the end stamps
  /// and, in SO(4), at the midpoint; elsewhere it departs from the screw motion by O(angle^3)
  /// in rotation and O(angle |t|) in translation (measured in docs/registration.md).
  kSo4Chordal,
};

struct InterpolationSettings {
  InterpolationMethod method = InterpolationMethod::kGeodesic;
  double so4_eps = 0.01;            ///< eps of eq. 48 for kSo4Chordal [1/m]
  double jacobian_step = 1e-6;      ///< central-difference step of the covariance Jacobian [rad, m]
  bool allow_extrapolation = false; ///< stamps outside [stamp_a, stamp_b] are an error otherwise
};

struct StampedPoseWithCovariance {
  SE3 T = SE3::Identity();
  Mat6 cov = Mat6::Zero();  ///< DESIGN.md tangent [rad^2, m^2]
  double stamp_s = 0.0;     ///< [s]
};

struct InterpolatedPose {
  SE3 T = SE3::Identity();
  Mat6 cov = Mat6::Zero();  ///< DESIGN.md tangent [rad^2, m^2]
  double fraction = 0.0;    ///< s = (stamp - stamp_a) / (stamp_b - stamp_a) = 1 - rho of eq. 53
  Mat6 J_out_a = Mat6::Zero();  ///< d(out tangent) / d(a tangent)
  Mat6 J_out_b = Mat6::Zero();
  Status status = Status::kInvalidInput;
};

/// The pose only (no covariance), for the fraction s in [0, 1].
SE3 interpolatePoseOnly(const SE3& T_a, const SE3& T_b, double s, const InterpolationSettings& settings = {});

/// Pose and covariance at `stamp_s`. The end poses are independent unless cross_ab (the 6x6
/// covariance E[d_a d_b^T]) is given. Covariance: first-order propagation through the whole
/// map, J_a Sigma_a J_a^T + J_b Sigma_b J_b^T (+ cross terms); for kSo4Chordal this is eq. 40
/// applied along the chain F -> blend -> orthonormalise -> F^-1.
InterpolatedPose interpolatePose(const StampedPoseWithCovariance& a, const StampedPoseWithCovariance& b, double stamp_s,
                                 const InterpolationSettings& settings = {},
                                 const Mat6* cross_ab = nullptr);

}  // namespace rigcal::registration

// Rotations and rigid transforms: SO(3)/SE(3) Exp and Log, the [+] perturbation of DESIGN.md,
// adjoints and interpolation.
//
// Conventions (DESIGN.md "Conventions"):
//  - T_a_b maps points in frame b into frame a.
//  - Tangent vectors are [rotation(3); translation(3)] in radians and metres.
//  - [+] is BALM2 eq. 27, a perturbation applied on the left (in the parent frame):
//        T [+] d = (Exp(d_r) R, Exp(d_r) t + d_t).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rigcal {

using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat3 = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix4d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using SE3 = Eigen::Isometry3d;

/// Skew-symmetric matrix [w]x with [w]x v = w x v.
Mat3 hat(const Vec3& w);

/// SO(3) exponential (Rodrigues), accurate for |phi| -> 0.
Mat3 expSO3(const Vec3& phi);

/// SO(3) logarithm, |phi| in [0, pi]; accurate near 0 and near pi (goes through the quaternion).
Vec3 logSO3(const Mat3& R);

/// Left Jacobian of SO(3) and its inverse.
Mat3 leftJacobianSO3(const Vec3& phi);
Mat3 leftJacobianInvSO3(const Vec3& phi);

/// The group exponential of SE(3) for the twist xi = [omega; rho] (rad, m).
SE3 expSE3(const Vec6& xi);
/// The group logarithm of SE(3), returning [omega; rho].
Vec6 logSE3(const SE3& T);

/// DESIGN.md [+] (BALM2 eq. 27): (Exp(d_r) R, Exp(d_r) t + d_t).
SE3 boxplus(const SE3& T, const Vec6& d);

/// The inverse of [+]: the d with T_b [+] d = T_a, i.e. d_r = Log(R_a R_b^T), d_t = t_a - Exp(d_r) t_b.
Vec6 boxminus(const SE3& T_a, const SE3& T_b);

/// Left perturbation as a transform: E(d) = (Exp(d_r), d_t), so T [+] d = E(d) * T.
SE3 leftPerturbation(const Vec6& d);

/// Adjoint for the [+] tangent: a left perturbation d of T_b maps to Ad(T_a_b) d of T_a_b * T_b.
/// Ad(T) = [[R, 0], [[t]x R, R]].
Mat6 adjoint(const SE3& T);

/// Geodesic interpolation on SE(3): T_a * Exp(s * Log(T_a^-1 T_b)), s in [0, 1] (extrapolates outside).
SE3 interpolate(const SE3& T_a, const SE3& T_b, double s);

/// Rotation from intrinsic Z-Y-X roll/pitch/yaw (R = Rz(yaw) Ry(pitch) Rx(roll)), radians.
Mat3 rotationFromRpy(const Vec3& rpy);
/// Roll, pitch, yaw (radians) of R, inverse of rotationFromRpy (pitch in [-pi/2, pi/2]).
Vec3 rpyFromRotation(const Mat3& R);

/// Makes a transform from rotation and translation.
SE3 makeSE3(const Mat3& R, const Vec3& t);

/// Angle of the rotation R_a^T R_b in radians, and the distance of the translations in metres.
double rotationDistance(const SE3& T_a, const SE3& T_b);
double translationDistance(const SE3& T_a, const SE3& T_b);

}  // namespace rigcal

#include "rigcal/core/registration/interpolation.h"

#include "rigcal/core/registration/se_n_map.h"

#include <cmath>

namespace rigcal::registration {

namespace {

SE3 so4Chordal(const SE3& T_a, const SE3& T_b, double s, double eps) {
  const Eigen::MatrixXd Xa = seToSo(T_a.linear(), T_a.translation(), eps);  // eq. 48-51
  const Eigen::MatrixXd Xb = seToSo(T_b.linear(), T_b.translation(), eps);
  const double rho = 1.0 - s;                                               // eq. 53
  const Eigen::MatrixXd X = orthonormalise(rho * Xa + (1.0 - rho) * Xb).X;  // eq. 52, 54
  const SePose p = soToSe(X, eps);                                          // F^-1
  return makeSE3(p.R, p.t);
}

}  // namespace

SE3 interpolatePoseOnly(const SE3& T_a, const SE3& T_b, double s, const InterpolationSettings& settings) {
  if (settings.method == InterpolationMethod::kSo4Chordal) return so4Chordal(T_a, T_b, s, settings.so4_eps);
  return T_a * expSE3(s * logSE3(T_a.inverse() * T_b));
}

InterpolatedPose interpolatePose(const StampedPoseWithCovariance& a, const StampedPoseWithCovariance& b, double stamp_s,
                                 const InterpolationSettings& settings, const Mat6* cross_ab) {
  InterpolatedPose out;
  const double span = b.stamp_s - a.stamp_s;
  if (!(span > 0.0) || !std::isfinite(stamp_s) || !a.T.matrix().allFinite() || !b.T.matrix().allFinite())
    return out;
  out.fraction = (stamp_s - a.stamp_s) / span;
  if (!settings.allow_extrapolation && (out.fraction < 0.0 || out.fraction > 1.0)) return out;
  const double s = out.fraction;
  out.T = interpolatePoseOnly(a.T, b.T, s, settings);

  // Central differences of the whole map in the [+] tangents of both ends.
  const double h = settings.jacobian_step;
  for (int k = 0; k < 6; ++k) {
    Vec6 d = Vec6::Zero();
    d(k) = h;
    const SE3 ap = interpolatePoseOnly(boxplus(a.T, d), b.T, s, settings);
    const SE3 am = interpolatePoseOnly(boxplus(a.T, -d), b.T, s, settings);
    const SE3 bp = interpolatePoseOnly(a.T, boxplus(b.T, d), s, settings);
    const SE3 bm = interpolatePoseOnly(a.T, boxplus(b.T, -d), s, settings);
    out.J_out_a.col(k) = (boxminus(ap, out.T) - boxminus(am, out.T)) / (2.0 * h);
    out.J_out_b.col(k) = (boxminus(bp, out.T) - boxminus(bm, out.T)) / (2.0 * h);
  }
  out.cov = out.J_out_a * a.cov * out.J_out_a.transpose() + out.J_out_b * b.cov * out.J_out_b.transpose();
  if (cross_ab) {
    const Mat6 c = out.J_out_a * (*cross_ab) * out.J_out_b.transpose();
    out.cov += c + c.transpose();
  }
  out.cov = 0.5 * (out.cov + out.cov.transpose());
  out.status = out.T.matrix().allFinite() && out.cov.allFinite() ? Status::kOk : Status::kNumericalFailure;
  return out;
}

}  // namespace rigcal::registration

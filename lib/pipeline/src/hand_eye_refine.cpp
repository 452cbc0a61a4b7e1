#include "rigcal/pipeline/hand_eye_refine.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <cmath>

namespace rigcal {

namespace {

constexpr double kDeg = M_PI / 180.0;
/// The residuals are divided by the settings' Huber thresholds, so the loss switches at 1 [-].
constexpr double kHuberNormalised = 1.0;

// Residuals of A X = X B with X = (Exp(d) R0, t): rotation Log(R_A R_X R_B^T R_X^T) / sigma_r and
// translation (R_A t_X + t_A - R_X t_B - t_X) / sigma_t.
struct HandEyeRotationResidual {
  Mat3 Ra, Rb, R0;
  double inv_sigma;
  template <typename T>
  bool operator()(const T* d, T* res) const {
    T Rd[9];
    ceres::AngleAxisToRotationMatrix(d, Rd);  // column-major
    Eigen::Map<const Eigen::Matrix<T, 3, 3>> Md(Rd);
    const Eigen::Matrix<T, 3, 3> Rx = Md * R0.cast<T>();
    const Eigen::Matrix<T, 3, 3> E = Ra.cast<T>() * Rx * Rb.cast<T>().transpose() * Rx.transpose();
    T aa[3];
    ceres::RotationMatrixToAngleAxis(E.data(), aa);
    for (int i = 0; i < 3; ++i) res[i] = aa[i] * T(inv_sigma);
    return true;
  }
};

struct HandEyeTranslationResidual {
  Mat3 Ra, R0;
  Vec3 ta, tb;
  double inv_sigma;
  template <typename T>
  bool operator()(const T* d, const T* t, T* res) const {
    T Rd[9];
    ceres::AngleAxisToRotationMatrix(d, Rd);
    Eigen::Map<const Eigen::Matrix<T, 3, 3>> Md(Rd);
    const Eigen::Matrix<T, 3, 3> Rx = Md * R0.cast<T>();
    Eigen::Map<const Eigen::Matrix<T, 3, 1>> tx(t);
    const Eigen::Matrix<T, 3, 1> r = Ra.cast<T>() * tx + ta.cast<T>() - Rx * tb.cast<T>() - tx;
    for (int i = 0; i < 3; ++i) res[i] = r(i) * T(inv_sigma);
    return true;
  }
};

}  // namespace

HandEyeResult refineHandEye(const std::vector<MotionPair>& pairs, const SE3& initial, const HandEyeSettings& s) {
  HandEyeResult out;
  out.pairs = static_cast<int>(pairs.size());
  out.X_closed_form = initial;
  out.X = initial;
  out.axis_spread = pairs.empty() ? 0.0 : motionAxisSpread(pairs);
  if (pairs.size() < 2) {
    out.status = HandEyeStatus::kTooFewPairs;
    out.message = "too few motion pairs";
    return out;
  }
  double d[3] = {0, 0, 0};
  double t[3] = {initial.translation().x(), initial.translation().y(), initial.translation().z()};
  const Mat3 R0 = initial.linear();
  ceres::Problem problem;
  for (const auto& p : pairs) {
    // Huber on the normalised residual norm: threshold kHuberNormalised = huber_*_ of the settings.
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<HandEyeRotationResidual, 3, 3>(
                                 new HandEyeRotationResidual{p.A.linear(), p.B.linear(), R0,
                                                             1.0 / (s.huber_rotation_deg * kDeg)}),
                             new ceres::HuberLoss(kHuberNormalised), d);
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<HandEyeTranslationResidual, 3, 3, 3>(
                                 new HandEyeTranslationResidual{p.A.linear(), R0, p.A.translation(),
                                                                p.B.translation(), 1.0 / s.huber_translation_m}),
                             new ceres::HuberLoss(kHuberNormalised), d, t);
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = s.max_iterations;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  const Vec3 dv(d[0], d[1], d[2]);
  const Vec3 tv(t[0], t[1], t[2]);
  if (!summary.IsSolutionUsable() || !dv.allFinite() || !tv.allFinite()) {
    out.status = HandEyeStatus::kFailed;
    out.message = "Ceres: " + summary.message;
    return out;
  }
  out.X = makeSE3(expSO3(dv) * R0, tv);
  handEyeResiduals(pairs, &out);
  out.status = out.axis_spread < s.min_axis_spread ? HandEyeStatus::kDegenerate : HandEyeStatus::kOk;
  out.message = "Ceres " + std::to_string(summary.iterations.size()) + " iterations (Huber)";
  return out;
}

}  // namespace rigcal

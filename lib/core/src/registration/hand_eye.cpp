#include "rigcal/core/registration/hand_eye.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

#include "rigcal/core/registration/se_n_map.h"

namespace rigcal {

namespace {

constexpr double kDeg = M_PI / 180.0;
/// Floor of the largest motion translation in the eq. 48 scale eps = eps_times_translation / t_max,
/// so motions without translation do not make eps infinite [m].
constexpr double kMinScaleTranslationM = 1e-3;
/// Ridge of the translation normal equations, relative to their trace [-], and the trace's floor.
constexpr double kHandEyeTranslationRidge = 1e-9;
constexpr double kMinNormalTrace = 1e-12;
/// The SO(4) rotation is kept while its rotation residual is at most this factor times the SO(3)
/// rotation-only solution's (ties go to SO(4), which uses the translations too) [-].
constexpr double kSo4ResidualTolerance = 1.05;
/// A 3x3 block of the SO(4) null vector with a determinant below this is not a rotation [-].
constexpr double kMinRotationDeterminant = 0.5;

// Rotation-only linear hand-eye in SO(3): the null vector of sum_i K_i^T K_i with
// K_i = I (x) R_A - R_B^T (x) I (vec(R_A Y - Y R_B) = K_i vec(Y)), orthonormalised. Used as the
// yardstick of the SO(4) solution (the better of the two by rotation residual is kept).
Mat3 rotationHandEyeSO3(const std::vector<MotionPair>& pairs) {
  Eigen::Matrix<double, 9, 9> N = Eigen::Matrix<double, 9, 9>::Zero();
  for (const auto& p : pairs) {
    Eigen::Matrix<double, 9, 9> K;
    const Mat3 Ra = p.A.linear(), Rb = p.B.linear();
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) K.block<3, 3>(3 * r, 3 * c) = (r == c ? Ra : Mat3::Zero()) - Rb(c, r) * Mat3::Identity();
    N += K.transpose() * K;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> es(N);
  Eigen::Matrix<double, 9, 1> y = es.eigenvectors().col(0);
  Mat3 Y = Eigen::Map<Mat3>(y.data());
  if (Y.determinant() < 0.0) Y = -Y;
  const auto o = registration::orthonormalise(Y);
  return o.X.rows() == 3 ? Mat3(o.X) : Mat3::Identity();
}

}  // namespace

const char* toString(HandEyeStatus status) {
  switch (status) {
    case HandEyeStatus::kOk: return "ok";
    case HandEyeStatus::kTooFewPairs: return "too few motion pairs";
    case HandEyeStatus::kDegenerate: return "degenerate";
    case HandEyeStatus::kFailed: return "failed";
  }
  return "?";
}

std::vector<MotionPair> motionPairs(const std::vector<SE3>& T_W_B, const std::vector<std::optional<SE3>>& T_0_L,
                                    const HandEyeSettings& s) {
  std::vector<MotionPair> all;
  const std::size_t n = std::min(T_W_B.size(), T_0_L.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (!T_0_L[i]) continue;
    for (std::size_t j = i + 1; j < n; ++j) {
      if (!T_0_L[j]) continue;
      const SE3 A = T_W_B[i].inverse() * T_W_B[j];
      const double angle = Eigen::AngleAxisd(A.linear()).angle();
      if (angle < s.min_pair_rotation_deg * kDeg || angle > s.max_pair_rotation_deg * kDeg) continue;
      all.push_back(MotionPair{A, T_0_L[i]->inverse() * *T_0_L[j]});
    }
  }
  if (all.size() <= s.max_pairs || s.max_pairs == 0) return all;
  std::vector<MotionPair> kept;
  const double stride = static_cast<double>(all.size()) / static_cast<double>(s.max_pairs);
  for (std::size_t p = 0; p < s.max_pairs; ++p) kept.push_back(all[static_cast<std::size_t>(p * stride)]);
  return kept;
}

void handEyeResiduals(const std::vector<MotionPair>& pairs, HandEyeResult* r) {
  double sr = 0.0, st = 0.0;
  const Mat3 Rx = r->X.linear();
  const Vec3 tx = r->X.translation();
  for (const auto& p : pairs) {
    const Mat3 E = p.A.linear() * Rx * (Rx * p.B.linear()).transpose();
    sr += std::pow(Eigen::AngleAxisd(E).angle(), 2);
    st += ((p.A.linear() - Mat3::Identity()) * tx + p.A.translation() - Rx * p.B.translation()).squaredNorm();
  }
  const double n = std::max<std::size_t>(1, pairs.size());
  r->rotation_rms_deg = std::sqrt(sr / n) / kDeg;
  r->translation_rms_m = std::sqrt(st / n);
}

Vec3 handEyeTranslation(const std::vector<MotionPair>& pairs, const Mat3& Rx, const Vec3& t_prior) {
  Mat3 N = Mat3::Zero();
  Vec3 b = Vec3::Zero();
  for (const auto& p : pairs) {
    const Mat3 C = p.A.linear() - Mat3::Identity();
    N += C.transpose() * C;
    b += C.transpose() * (Rx * p.B.translation() - p.A.translation());
  }
  const double ridge = kHandEyeTranslationRidge * std::max(N.trace(), kMinNormalTrace);
  return (N + ridge * Mat3::Identity()).ldlt().solve(b + ridge * t_prior);
}

double motionAxisSpread(const std::vector<MotionPair>& pairs) {
  Mat3 S = Mat3::Zero();
  for (const auto& p : pairs) {
    const Eigen::AngleAxisd aa(p.A.linear());
    S += aa.axis() * aa.axis().transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Mat3> es(S);
  return es.eigenvalues()(2) > 0.0 ? es.eigenvalues()(0) / es.eigenvalues()(2) : 0.0;
}

HandEyeResult solveHandEye(const std::vector<MotionPair>& pairs, const HandEyeSettings& s) {
  HandEyeResult out;
  out.pairs = static_cast<int>(pairs.size());
  if (pairs.size() < 2) {
    out.status = HandEyeStatus::kTooFewPairs;
    out.message = std::to_string(pairs.size()) + " motion pairs with " + std::to_string(s.min_pair_rotation_deg) +
                  "-" + std::to_string(s.max_pair_rotation_deg) + " deg of rotation (need 2 with different axes)";
    return out;
  }
  out.axis_spread = motionAxisSpread(pairs);
  // eq. 48 scale: eps |t| <= eps_times_translation for every motion.
  double t_max = kMinScaleTranslationM;
  for (const auto& p : pairs) t_max = std::max({t_max, p.A.translation().norm(), p.B.translation().norm()});
  const double eps = s.eps_times_translation / t_max;

  // SO(4): F(A) Y = Y F(B) (the images of A X = X B under eq. 48-51, exact to O(eps^2 |t|^2)),
  // vec(F(A) Y - Y F(B)) = (I (x) F(A) - F(B)^T (x) I) vec(Y); Y is the null vector of the stacked
  // system (smallest eigenvector of its normal matrix), orthonormalised by eq. 49-51.
  Eigen::Matrix<double, 16, 16> N = Eigen::Matrix<double, 16, 16>::Zero();
  for (const auto& p : pairs) {
    const Eigen::Matrix4d Fa = registration::seToSo(p.A.linear(), p.A.translation(), eps);
    const Eigen::Matrix4d Fb = registration::seToSo(p.B.linear(), p.B.translation(), eps);
    Eigen::Matrix<double, 16, 16> K;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r)
        K.block<4, 4>(4 * r, 4 * c) = (r == c ? Fa : Eigen::Matrix4d::Zero()) - Fb(c, r) * Eigen::Matrix4d::Identity();
    N += K.transpose() * K;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 16, 16>> es(N);
  Eigen::Matrix<double, 16, 1> y = es.eigenvectors().col(0);
  Eigen::Matrix4d Y = Eigen::Map<Eigen::Matrix4d>(y.data());
  if (Y(3, 3) < 0.0) Y = -Y;  // F(X) has F_44 = 1: the sign of the null vector
  const registration::Orthonormalised o = registration::orthonormalise(Y);
  Mat3 Rx = Mat3::Identity();
  Vec3 t_so4 = Vec3::Zero();
  bool so4_ok = o.X.rows() == 4 && o.status == registration::Status::kOk;
  if (so4_ok) {
    const registration::SePose se = registration::soToSe(o.X, eps);
    Rx = se.R;
    t_so4 = se.t;
    so4_ok = Rx.allFinite() && t_so4.allFinite() && Rx.determinant() > kMinRotationDeterminant;
  }
  // The SO(4) null space is well separated only when eps t is not tiny against the rotation
  // part; compare with the SO(3) rotation-only solution and keep the better rotation.
  const Mat3 R3 = rotationHandEyeSO3(pairs);
  HandEyeResult a, b;
  a.X = makeSE3(so4_ok ? Rx : R3, Vec3::Zero());
  b.X = makeSE3(R3, Vec3::Zero());
  handEyeResiduals(pairs, &a);
  handEyeResiduals(pairs, &b);
  const bool use_so4 = so4_ok && a.rotation_rms_deg <= b.rotation_rms_deg * kSo4ResidualTolerance;
  const Mat3 R = use_so4 ? Rx : R3;
  out.X = makeSE3(R, handEyeTranslation(pairs, R, use_so4 ? t_so4 : Vec3::Zero()));
  out.X_closed_form = out.X;
  handEyeResiduals(pairs, &out);
  out.status = out.axis_spread < s.min_axis_spread ? HandEyeStatus::kDegenerate : HandEyeStatus::kOk;
  out.message = std::string(use_so4 ? "SO(4) linear rotation" : "SO(3) linear rotation (SO(4) residual larger)") +
                ", " + std::to_string(pairs.size()) + " pairs";
  if (out.status == HandEyeStatus::kDegenerate)
    out.message += "; the motions rotate about one axis only (rotation about it and translation along it are free)";
  return out;
}

}  // namespace rigcal

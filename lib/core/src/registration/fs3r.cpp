#include "rigcal/core/registration/fs3r.h"

#include "rigcal/core/registration/umeyama.h"

#include <cmath>

namespace rigcal::registration {

namespace {

/// Determinant of the 3x3 minor of M without row i and column j.
double minor3(const Mat4& M, int i, int j) {
  int r[3], c[3];
  for (int k = 0, a = 0, b = 0; k < 4; ++k) {
    if (k != i) r[a++] = k;
    if (k != j) c[b++] = k;
  }
  return M(r[0], c[0]) * (M(r[1], c[1]) * M(r[2], c[2]) - M(r[1], c[2]) * M(r[2], c[1])) -
         M(r[0], c[1]) * (M(r[1], c[0]) * M(r[2], c[2]) - M(r[1], c[2]) * M(r[2], c[0])) +
         M(r[0], c[2]) * (M(r[1], c[0]) * M(r[2], c[1]) - M(r[1], c[1]) * M(r[2], c[0]));
}

/// Frobenius norm of the cofactor matrix of H (= sqrt(sum of squared singular-value pairs)).
double cofactorNorm(const Mat3& H) {
  double sum = 0.0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const int i1 = (i + 1) % 3, i2 = (i + 2) % 3, j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const double c = H(i1, j1) * H(i2, j2) - H(i1, j2) * H(i2, j1);
      sum += c * c;
    }
  }
  return std::sqrt(sum);
}

/// A unit vector orthogonal to the row space of M, for M of rank <= 2 (double top eigenvalue).
Eigen::Vector4d nullVectorRank2(const Mat4& M) {
  Eigen::Index ia = 0;
  M.rowwise().squaredNorm().maxCoeff(&ia);
  Eigen::Vector4d a = M.row(ia).transpose();
  const double na = a.norm();
  if (na > 0.0) a /= na;
  Eigen::Vector4d b = Eigen::Vector4d::Zero();
  double best = 0.0;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector4d c = M.row(k).transpose() - a.dot(M.row(k).transpose()) * a;
    if (c.squaredNorm() > best) { best = c.squaredNorm(); b = c; }
  }
  if (best > 0.0) b /= std::sqrt(best);
  Eigen::Vector4d v = Eigen::Vector4d::Zero();
  best = -1.0;
  for (int k = 0; k < 4; ++k) {
    Eigen::Vector4d e = Eigen::Vector4d::Unit(k);
    e -= a.dot(e) * a + b.dot(e) * b;
    if (e.squaredNorm() > best) { best = e.squaredNorm(); v = e; }
  }
  return v.normalized();
}

}  // namespace

Fs3rRotation fs3rRotation(const Mat3& H_in, const Fs3rSettings& settings) {
  Fs3rRotation out;
  if (!H_in.allFinite()) return out;
  const double scale = H_in.norm();
  if (!(scale > 0.0)) {
    out.status = Status::kDegenerate;  // all points coincide: any rotation is optimal
    return out;
  }
  const Mat3 H = H_in / scale;  // the solution is scale-invariant; keeps tau_3 ~ 1, T_0 ~ 1
  const Mat4 W = fs3rW(H);      // eq. 2 (= G of eq. 6, shown by eq. 8-9)

  // eq. 5: coefficients of lambda^4 + tau1 lambda^2 + tau2 lambda + tau3 (eq. 4).
  const double tau1 = -2.0 * H.squaredNorm();
  const double tau2 = -8.0 * H.determinant();
  const double tau3 = W.determinant();

  // Algorithm 1 step 4 (eq. 11, 13-18 without complex numbers).
  const double T0 = 2.0 * tau1 * tau1 * tau1 + 27.0 * tau2 * tau2 - 72.0 * tau1 * tau3;
  const double k = std::max(0.0, tau1 * tau1 + 12.0 * tau3);
  const double theta = std::atan2(std::sqrt(std::max(0.0, 4.0 * k * k * k - T0 * T0)), T0);
  const double alpha_T1 = std::cbrt(2.0) * std::sqrt(k) * std::cos(theta / 3.0);
  // Step 5: T2 = |alpha_T2| (eq. 17: T2 is real).
  const double T2 = std::sqrt(std::max(0.0, -4.0 * tau1 + 2.0 * std::cbrt(4.0) * alpha_T1));
  const double xi = settings.degenerate_tolerance;
  const double sqrt6 = std::sqrt(6.0);
  double lambda;
  if (std::abs(tau2) > xi && T2 > xi) {
    // eq. 10, lambda_2 (the largest root).
    lambda = (T2 + std::sqrt(std::max(0.0, -T2 * T2 - 12.0 * tau1 - 12.0 * sqrt6 * tau2 / T2))) /
             (2.0 * sqrt6);
  } else {
    // eq. 21-25: tau2 = -8 det(H) -> 0 leaves the biquadratic lambda^4 + tau1 lambda^2 + tau3 = 0
    // with top root lambda^2 = (-tau1 + sqrt(tau1^2 - 4 tau3)) / 2. Near a double root the
    // discriminant is rounding noise and its sqrt would leave ~1e-8 in lambda, so it is taken
    // from its exact rank-2 value sqrt(tau1^2 - 4 tau3) = 4 sigma1 sigma2 = 4 ||adj(H)||_F
    // (products of entries of H, no cancellation). With sigma2 = 0 (eq. 22) this is eq. 25,
    // lambda_max = sqrt(-tau1 / 2).
    out.degenerate_branch = true;
    const double adjH = cofactorNorm(H);
    lambda = std::sqrt(std::max(0.0, -0.5 * tau1 + 2.0 * adjH));
    // Gap to the second eigenvalue sqrt(-tau1 / 2 - 2 ||adj H||) = sigma1 - sigma2.
    const double lambda2 = std::sqrt(std::max(0.0, -0.5 * tau1 - 2.0 * adjH));
    out.double_eigenvalue = (lambda - lambda2) < settings.double_eigenvalue_tolerance;
  }
  // Newton polish on eq. 4 (kept only while it reduces |f|).
  for (int it = 0; it < settings.newton_polish_steps; ++it) {
    const double f = ((lambda * lambda + tau1) * lambda + tau2) * lambda + tau3;
    const double fp = (4.0 * lambda * lambda + 2.0 * tau1) * lambda + tau2;
    if (!(std::abs(fp) > 1e-300)) break;
    const double next = lambda - f / fp;
    const double fn = ((next * next + tau1) * next + tau2) * next + tau3;
    if (!(std::abs(fn) < std::abs(f))) break;
    lambda = next;
  }
  out.lambda_max = lambda;

  // Step 6, eq. 19-20: q is a column of adj(W - lambda I) (rank 3 -> adj = c q q^T). Eq. 20 is
  // column 4; the column with the largest diagonal cofactor is used so that a quaternion with
  // q3 ~ 0 (a half-turn) does not lose its digits.
  const Mat4 M = W - lambda * Mat4::Identity();
  int best = 3;
  double best_c = std::abs(minor3(M, 3, 3));
  for (int j = 0; j < 3; ++j) {
    const double c = std::abs(minor3(M, j, j));
    if (c > best_c) { best_c = c; best = j; }
  }
  Eigen::Vector4d q;
  if (best_c > settings.null_space_tolerance) {
    for (int i = 0; i < 4; ++i) q(i) = (((i + best) % 2) ? -1.0 : 1.0) * minor3(M, i, best);
  } else {
    // Double top eigenvalue (eq. 22 with equality: collinear points): q spans a 2-D set.
    q = nullVectorRank2(M);
    out.double_eigenvalue = true;
  }
  const double qn = q.norm();
  if (!(qn > 0.0) || !q.allFinite()) {
    out.status = Status::kNumericalFailure;
    return out;
  }
  out.q = q / qn;
  out.R = quaternionToRotation(out.q);  // step 7
  out.status = out.double_eigenvalue ? Status::kDegenerate : Status::kOk;
  return out;
}

Rigid3 fs3r(const CrossCovariance3& cc, const Fs3rSettings& settings) {
  if (!cc.valid) return {};
  const Fs3rRotation rot = fs3rRotation(cc.H, settings);
  if (rot.status == Status::kNumericalFailure || rot.status == Status::kInvalidInput) {
    Rigid3 out;
    out.status = rot.status;
    return out;
  }
  return completeWithTranslation(cc, rot.R, rot.status);
}

Rigid3 fs3r(const Eigen::Matrix3Xd& source, const Eigen::Matrix3Xd& target,
            const Eigen::VectorXd& weights, const Fs3rSettings& settings) {
  return fs3r(crossCovariance(source, target, weights), settings);
}

}  // namespace rigcal::registration

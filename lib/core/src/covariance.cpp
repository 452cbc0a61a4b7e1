#include "rigcal/core/covariance.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "rigcal/core/cost.h"
#include "rigcal/core/covariance_sandwich.h"
#include "covariance_scaling.h"

namespace rigcal {

Eigen::MatrixXd covarianceFromInformation(const Eigen::MatrixXd& information,
                                          const CovarianceSettings& settings) {
  const Eigen::Index n = information.rows();
  if (n == 0) return information;
  const Eigen::VectorXd d = detail::limitScale(settings, n);
  const detail::ScaledEigenBasis basis(
      d.asDiagonal() * (0.5 * (information + information.transpose())) * d.asDiagonal(), settings);
  const auto& es = basis.es;
  Eigen::VectorXd var(n);
  for (Eigen::Index i = 0; i < n; ++i)
    var(i) = basis.observed(i) ? std::min(1.0 / es.eigenvalues()(i), kUnobservableVariance) : kUnobservableVariance;
  const Eigen::MatrixXd cov_scaled = es.eigenvectors() * var.asDiagonal() * es.eigenvectors().transpose();
  return d.asDiagonal() * cov_scaled * d.asDiagonal();
}

namespace {

// The extrinsic part of the rig information with the poses eliminated: S = H_ee - H_ep H_pp^+ H_pe
// and P = [-H_ep H_pp^+, I], which maps a gradient on all blocks to the one S sees (so the
// linearised error of the extrinsics is -S^-1 P g).
struct PoseElimination {
  Eigen::MatrixXd S;
  Eigen::MatrixXd P;
};

PoseElimination eliminatePoses(const Eigen::MatrixXd& information, Eigen::Index first) {
  const Eigen::Index n = information.rows(), m = n - first;
  const Eigen::MatrixXd H = 0.5 * (information + information.transpose());
  PoseElimination out;
  out.P = Eigen::MatrixXd::Zero(m, n);
  out.P.rightCols(m).setIdentity();
  if (first == 0) {
    out.S = H;
    return out;
  }
  // H_pp^+ from its eigen-decomposition; eigenvalues at round-off level of the top are null.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(H.topLeftCorner(first, first));
  const double top = std::max(es.eigenvalues().cwiseAbs().maxCoeff(), 1e-300);
  const Eigen::VectorXd inv = es.eigenvalues().unaryExpr(
      [top](double l) { return l > 1e-12 * top ? 1.0 / l : 0.0; });
  const Eigen::MatrixXd V = es.eigenvectors();
  const Eigen::MatrixXd K = H.bottomLeftCorner(m, first) * V * inv.asDiagonal() * V.transpose();
  out.S = H.bottomRightCorner(m, m) - K * H.topRightCorner(first, m);
  out.P.leftCols(first) = -K;
  return out;
}

}  // namespace

Eigen::MatrixXd marginalCovarianceFromInformation(const Eigen::MatrixXd& information, Eigen::Index first,
                                                  const CovarianceSettings& settings) {
  return covarianceFromInformation(eliminatePoses(information, first).S, settings);
}

Eigen::MatrixXd marginalSandwich(const Eigen::MatrixXd& hessian, const Eigen::MatrixXd& meat_all,
                                 Eigen::Index first, const CovarianceSettings& settings) {
  const PoseElimination pe = eliminatePoses(hessian, first);
  const Eigen::Index m = pe.S.rows();
  const Eigen::VectorXd d = detail::limitScale(settings, m);
  const Eigen::MatrixXd S = d.asDiagonal() * pe.S * d.asDiagonal();
  const Eigen::MatrixXd meat = d.asDiagonal() * (pe.P * meat_all * pe.P.transpose()) * d.asDiagonal();
  const detail::ScaledEigenBasis basis(0.5 * (S + S.transpose()), settings);
  const auto& es = basis.es;
  Eigen::VectorXd inv(m), unobservable(m);
  for (Eigen::Index i = 0; i < m; ++i) {
    const bool seen = basis.observed(i);  // relative only: any scaling of H
    inv(i) = seen ? 1.0 / es.eigenvalues()(i) : 0.0;
    unobservable(i) = seen ? 0.0 : kUnobservableVariance;
  }
  const Eigen::MatrixXd& V = es.eigenvectors();
  const Eigen::MatrixXd Sinv = V * inv.asDiagonal() * V.transpose();
  const Eigen::MatrixXd cov_scaled = Sinv * meat * Sinv + V * unobservable.asDiagonal() * V.transpose();
  return d.asDiagonal() * cov_scaled * d.asDiagonal();
}

Eigen::MatrixXd coveringCovariance(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  // With A = L L^T and L^-1 B L^-T = Q diag(m) Q^T: L Q diag(max(m, 1)) Q^T L^T. Along every
  // direction of the generalised eigenbasis it has the larger of the two variances.
  const Eigen::LLT<Eigen::MatrixXd> llt(0.5 * (A + A.transpose()));
  const Eigen::MatrixXd L = llt.matrixL();
  const Eigen::MatrixXd Binv = llt.matrixL().solve(Eigen::MatrixXd(0.5 * (B + B.transpose())));
  const Eigen::MatrixXd M = llt.matrixL().solve(Binv.transpose());  // L^-1 B L^-T
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (M + M.transpose()));
  const Eigen::MatrixXd LQ = L * es.eigenvectors();
  return LQ * es.eigenvalues().cwiseMax(1.0).asDiagonal() * LQ.transpose();
}

Mat6 ExtrinsicCovariance::block(int k) const { return marginalBlock(covariance, index[k]); }

Eigen::Matrix<double, 12, 12> ExtrinsicCovariance::joint(int a, int b) const {
  return jointBlock(covariance, index[a], index[b]);
}

ExtrinsicCovariance extrinsicCovariance(const RigProblem& problem, const RigState& state,
                                        const CovarianceSettings& settings, bool at_solution) {
  // Rig layout (rig.h): the free poses, then the free extrinsics.
  ExtrinsicCovariance out;
  int first = problem.numParameters();
  for (int k = 0; k < problem.numLidars(); ++k)
    if (problem.extrinsicIndex(k) >= 0) first = std::min(first, problem.extrinsicIndex(k));
  for (int k = 0; k < problem.numLidars(); ++k)
    out.index.push_back(problem.extrinsicIndex(k) < 0 ? -1 : problem.extrinsicIndex(k) - first);
  double cost;
  Eigen::VectorXd J;
  Eigen::MatrixXd H, G;
  problem.linearize(state, &cost, &J, &H, /*information_scaling=*/true, at_solution ? &G : nullptr);
  out.laplace = marginalCovarianceFromInformation(H, first, settings);
  if (!at_solution) {
    out.covariance = out.laplace;
    return out;
  }
  out.empirical = marginalSandwich(H, G, first, settings);
  Eigen::MatrixXd H_cost;  // the sandwich of eq. 52 is in the cost's own scaling
  problem.linearize(state, &cost, &J, &H_cost);
  out.model = marginalSandwich(H_cost, sandwichMeat(problem, state), first, settings);
  out.covariance = coveringCovariance(coveringCovariance(out.laplace, out.empirical), out.model);
  return out;
}

Mat6 marginalBlock(const Eigen::MatrixXd& covariance, int index) {
  return covariance.block<6, 6>(index, index);
}

Eigen::Matrix<double, 12, 12> jointBlock(const Eigen::MatrixXd& covariance, int a, int b) {
  Eigen::Matrix<double, 12, 12> J;
  J << covariance.block<6, 6>(a, a), covariance.block<6, 6>(a, b), covariance.block<6, 6>(b, a),
      covariance.block<6, 6>(b, b);
  return J;
}

Mat6 relativeCovariance(const SE3& T_B_a, const Eigen::Matrix<double, 12, 12>& joint) {
  // T_a_b = T_B_a^-1 T_B_b. A left perturbation e_b of T_B_b gives T_B_a^-1 E(e_b) T_B_b
  // = E(Ad(T_B_a^-1) e_b) T_a_b; a left perturbation e_a of T_B_a gives
  // (E(e_a) T_B_a)^-1 T_B_b = T_B_a^-1 E(-e_a) T_B_b, i.e. -Ad(T_B_a^-1) e_a (first order).
  const Mat6 Ad = adjoint(T_B_a.inverse());
  Eigen::Matrix<double, 6, 12> Jr;
  Jr << -Ad, Ad;
  return Jr * joint * Jr.transpose();
}

Observability analyseObservability(const Mat6& covariance, const CovarianceSettings& settings) {
  // Scale to the limits, so that 1 means "at the limit" for rotation and translation alike.
  Vec6 lim;
  const double rot_lim = settings.max_stddev_rotation_deg * M_PI / 180.0;
  lim << rot_lim, rot_lim, rot_lim, settings.max_stddev_translation_m,
      settings.max_stddev_translation_m, settings.max_stddev_translation_m;
  const Mat6 S = lim.cwiseInverse().asDiagonal() * covariance * lim.cwiseInverse().asDiagonal();
  Eigen::SelfAdjointEigenSolver<Mat6> es(0.5 * (S + S.transpose()));
  const Vec6 dir_scaled = es.eigenvectors().col(5);
  Vec6 dir = lim.asDiagonal() * dir_scaled;  // back to physical units
  Observability o;
  const double rot_part = dir.head<3>().norm() / rot_lim;
  const double trans_part = dir.tail<3>().norm() / settings.max_stddev_translation_m;
  o.weakest_is_rotation = rot_part >= trans_part;
  o.weakest_direction = dir.normalized();
  // 1-sigma along the weakest direction, in the units of its dominant part.
  const Vec3 axis = o.weakest_is_rotation ? o.weakest_direction.head<3>().normalized()
                                          : o.weakest_direction.tail<3>().normalized();
  const Mat3 block = o.weakest_is_rotation ? Mat3(covariance.topLeftCorner<3, 3>())
                                           : Mat3(covariance.bottomRightCorner<3, 3>());
  o.weakest_stddev = std::sqrt(std::max(0.0, axis.dot(block * axis)));
  o.ok = es.eigenvalues()(5) <= 1.0;
  static const char* names[3] = {"x", "y", "z"};
  int main_axis = 0;
  axis.cwiseAbs().maxCoeff(&main_axis);
  std::ostringstream os;
  if (o.weakest_is_rotation) {
    os << "rotation about " << names[main_axis] << " is constrained to +-"
       << o.weakest_stddev * 180.0 / M_PI << " deg";
  } else {
    os << "translation along " << names[main_axis] << " is constrained to +-"
       << o.weakest_stddev * 1000.0 << " mm";
  }
  const double lim_dominant = o.weakest_is_rotation ? rot_lim : settings.max_stddev_translation_m;
  if (o.weakest_stddev >= 0.5 * std::sqrt(kUnobservableVariance) * lim_dominant) {
    os = std::ostringstream();
    os << (o.weakest_is_rotation ? "rotation about " : "translation along ") << names[main_axis]
       << " is not observable from this capture";
  }
  static const char* axis_names[6] = {"roll", "pitch", "yaw", "translation x", "translation y",
                                      "translation z"};
  for (int i = 0; i < 6; ++i)
    if (std::sqrt(std::max(0.0, covariance(i, i))) > lim(i)) o.weak_axes.push_back(axis_names[i]);
  if (!o.weak_axes.empty()) {
    os << "; not constrained within the limits: ";
    for (std::size_t i = 0; i < o.weak_axes.size(); ++i) os << (i ? ", " : "") << o.weak_axes[i];
  }
  o.description = os.str();
  return o;
}

}  // namespace rigcal

#include "core/covariance.h"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <sstream>

#include "core/cost.h"

namespace rigcal {

Eigen::MatrixXd laplaceInformation(const RigProblem& problem, const RigState& state) {
  // Re-weight each feature by 1 / (2 sigma_i^2): the linearisation with per-feature scaling.
  double cost;
  Eigen::VectorXd J;
  Eigen::MatrixXd H;
  problem.linearize(state, &cost, &J, &H, /*information_scaling=*/true);
  return H;
}

namespace {

Vec6 blockLimits(const CovarianceSettings& s) {
  Vec6 lim;
  const double r = s.max_stddev_rotation_deg * M_PI / 180.0;
  lim << r, r, r, s.max_stddev_translation_m, s.max_stddev_translation_m, s.max_stddev_translation_m;
  return lim;
}

}  // namespace

Eigen::MatrixXd covarianceFromInformation(const Eigen::MatrixXd& information,
                                          const CovarianceSettings& settings) {
  const Eigen::Index n = information.rows();
  if (n == 0) return information;
  const Vec6 lim = blockLimits(settings);
  Eigen::VectorXd d(n);
  for (Eigen::Index b = 0; b + 6 <= n; b += 6) d.segment<6>(b) = lim;
  const Eigen::MatrixXd S = d.asDiagonal() * (0.5 * (information + information.transpose())) * d.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(S);
  const double top = std::max(es.eigenvalues().maxCoeff(), 1e-300);
  Eigen::VectorXd var(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double l = es.eigenvalues()(i);
    var(i) = l > settings.relative_eigen_floor * top ? std::min(1.0 / l, kUnobservableVariance)
                                                     : kUnobservableVariance;
  }
  const Eigen::MatrixXd cov_scaled = es.eigenvectors() * var.asDiagonal() * es.eigenvectors().transpose();
  return d.asDiagonal() * cov_scaled * d.asDiagonal();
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

#include "rigcal/core/registration/rigid3.h"

#include <cmath>

namespace rigcal::registration {

const char* toString(Status status) {
  switch (status) {
    case Status::kOk: return "ok";
    case Status::kDegenerate: return "degenerate";
    case Status::kInvalidInput: return "invalid_input";
    case Status::kNumericalFailure: return "numerical_failure";
  }
  return "unknown";
}

Eigen::VectorXd normalisedWeights(const Eigen::VectorXd& weights, Eigen::Index count) {
  if (count <= 0) return {};
  if (weights.size() == 0) return Eigen::VectorXd::Constant(count, 1.0 / static_cast<double>(count));
  if (weights.size() != count || !weights.allFinite() || (weights.array() < 0.0).any()) return {};
  const double sum = weights.sum();
  if (!(sum > 0.0)) return {};
  return weights / sum;
}

CrossCovariance3 crossCovariance(const Eigen::Matrix3Xd& source, const Eigen::Matrix3Xd& target,
                                 const Eigen::VectorXd& weights) {
  CrossCovariance3 cc;
  if (source.cols() != target.cols() || source.cols() == 0) return cc;
  const Eigen::VectorXd a = normalisedWeights(weights, source.cols());
  if (a.size() == 0) return cc;
  // Step 1: weighted means; step 2: H about the means (centred accumulation, eq. 7).
  cc.mean_target = target * a;
  cc.mean_source = source * a;
  cc.H = (target.colwise() - cc.mean_target) * a.asDiagonal() *
         (source.colwise() - cc.mean_source).transpose();
  cc.count = static_cast<std::size_t>(source.cols());
  cc.valid = cc.H.allFinite() && cc.mean_target.allFinite() && cc.mean_source.allFinite();
  return cc;
}

Rigid3 completeWithTranslation(const CrossCovariance3& cc, const Mat3& R, Status status) {
  Rigid3 out;
  out.R_target_source = R;
  out.t_target_source = cc.mean_target - R * cc.mean_source;
  out.status = status;
  if (!R.allFinite() || !out.t_target_source.allFinite()) {
    out.status = Status::kNumericalFailure;
    out.R_target_source.setIdentity();
    out.t_target_source.setZero();
  }
  return out;
}

double registrationLoss(const Eigen::MatrixXd& source, const Eigen::MatrixXd& target,
                        const Eigen::VectorXd& weights, const Eigen::MatrixXd& R,
                        const Eigen::VectorXd& t) {
  const Eigen::VectorXd a = normalisedWeights(weights, source.cols());
  if (a.size() == 0 || source.cols() != target.cols()) return std::nan("");
  const Eigen::MatrixXd e = (target - R * source).colwise() - t;
  return (e.colwise().squaredNorm().transpose().array() * a.array()).sum();
}

}  // namespace rigcal::registration

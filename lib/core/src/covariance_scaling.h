// Internal to lib/core: the limit-scaled eigenbasis that covarianceFromInformation,
// marginalSandwich and sandwichFromHessian invert in (docs/algorithms.md "Reported covariance").
// In the parameterisation x = D x_s, D = diag(limits) per 6-block, a variance of 1 is a 1-sigma at
// the configured limit, so one relative eigenvalue floor separates observed from unobserved
// directions whatever the units.
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

#include "rigcal/core/covariance.h"

namespace rigcal::detail {

/// diag(D): the limits [rad rad rad m m m] of CovarianceSettings repeated for every 6-block of n.
inline Eigen::VectorXd limitScale(const CovarianceSettings& s, Eigen::Index n) {
  Vec6 lim;
  const double r = s.max_stddev_rotation_deg * M_PI / 180.0;
  lim << r, r, r, s.max_stddev_translation_m, s.max_stddev_translation_m, s.max_stddev_translation_m;
  Eigen::VectorXd d(n);
  for (Eigen::Index b = 0; b + 6 <= n; b += 6) d.segment<6>(b) = lim;
  return d;
}

/// The eigen-decomposition of a limit-scaled information S_s (symmetric) and which of its
/// directions the data observes: eigenvalue above relative_eigen_floor x the largest.
struct ScaledEigenBasis {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es;
  double top = 0.0;
  double floor = 0.0;

  ScaledEigenBasis(const Eigen::MatrixXd& S_s, const CovarianceSettings& s)
      : es(S_s), top(std::max(es.eigenvalues().maxCoeff(), 1e-300)), floor(s.relative_eigen_floor * top) {}
  bool observed(Eigen::Index i) const { return es.eigenvalues()(i) > floor; }
};

}  // namespace rigcal::detail

// The covariance forms of a whole rig problem that only the tests compare (the product computes
// them with the poses marginalised, rigcal/core/covariance.h extrinsicCovariance).
#pragma once

#include <Eigen/Core>

#include "rigcal/core/covariance.h"
#include "rigcal/core/covariance_sandwich.h"
#include "rigcal/core/rig.h"

namespace rigcal::test {

/// Joint information of the free blocks for the Laplace form: sum_i w_i H_i / (2 sigma_i^2),
/// sigma_i the feature's noise sigma (cost = sum of squared distances, so Sigma = 2 sigma^2 H^-1).
inline Eigen::MatrixXd laplaceInformation(const RigProblem& problem, const RigState& state) {
  double cost;
  Eigen::VectorXd J;
  Eigen::MatrixXd H;
  problem.linearize(state, &cost, &J, &H, /*information_scaling=*/true);
  return H;
}

/// Sandwich covariance of all free blocks (numParameters x numParameters) at the state, from the
/// weighted Hessian of RigProblem::linearize and the clusters' noise moments (sandwichMeat), with
/// the pseudo-inverse of sandwichFromHessian. The robust weights are the problem's current ones
/// (call updateWeights(state) first, as the solver did).
inline Eigen::MatrixXd sandwichCovariance(const RigProblem& problem, const RigState& state,
                                          const CovarianceSettings& settings = {}) {
  double cost;
  Eigen::VectorXd J;
  Eigen::MatrixXd H;
  problem.linearize(state, &cost, &J, &H, /*information_scaling=*/false);  // weighted, as solved
  return sandwichFromHessian(H, sandwichMeat(problem, state), settings);
}

}  // namespace rigcal::test

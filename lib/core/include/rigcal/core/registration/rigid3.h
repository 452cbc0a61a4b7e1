// Shared types of the 3-D registration solvers (FS3R, Umeyama/SVD, Horn): the weighted
// cross-covariance they all start from, the result and the loss.
//
// Problem (FS3R eq. 1, Cayley paper eq. 3): min over R in SO(3), t of
//     L = sum_i a_i || b_i - R r_i - t ||^2,   a_i >= 0 normalised to sum a_i = 1,
// with b_i the target points and r_i the source points, so the result is T_target_source.
#pragma once

#include "rigcal/core/se3.h"

#include <Eigen/Core>

#include <cstddef>

namespace rigcal::registration {

enum class Status {
  kOk,               ///< a unique solution
  kDegenerate,       ///< a solution exists but is not unique (coplanar / collinear / too few points)
  kInvalidInput,     ///< sizes differ, no points, negative or zero total weight, non-finite input
  kNumericalFailure  ///< non-finite intermediate values
};
const char* toString(Status status);

/// Weighted centroids and centred cross-covariance (FS3R eq. 7, Algorithm 1 steps 1-2):
/// H = sum a_i (b_i - b_bar)(r_i - r_bar)^T with normalised weights a_i.
struct CrossCovariance3 {
  Vec3 mean_target = Vec3::Zero();  ///< b_bar [m]
  Vec3 mean_source = Vec3::Zero();  ///< r_bar [m]
  Mat3 H = Mat3::Zero();            ///< [m^2]
  std::size_t count = 0;            ///< number of correspondences
  bool valid = false;               ///< false: empty, size mismatch, non-positive total weight
};

/// Builds the cross-covariance from corresponding columns. weights: empty (equal) or one per column.
CrossCovariance3 crossCovariance(const Eigen::Matrix3Xd& source, const Eigen::Matrix3Xd& target,
                                 const Eigen::VectorXd& weights = Eigen::VectorXd());

struct Rigid3 {
  Mat3 R_target_source = Mat3::Identity();
  Vec3 t_target_source = Vec3::Zero();  ///< [m]
  Status status = Status::kInvalidInput;
  SE3 T_target_source() const { return makeSE3(R_target_source, t_target_source); }
};

/// Completes a rotation into a transform with t = b_bar - R r_bar (FS3R Algorithm 1 step 7).
Rigid3 completeWithTranslation(const CrossCovariance3& cc, const Mat3& R, Status status);

/// L of eq. 1 with normalised weights (empty = equal) [m^2].
double registrationLoss(const Eigen::MatrixXd& source, const Eigen::MatrixXd& target,
                        const Eigen::VectorXd& weights, const Eigen::MatrixXd& R,
                        const Eigen::VectorXd& t);

/// Normalised weights a_i (sum 1); empty input -> 1/N each. Returns an empty vector when the
/// weights are invalid (wrong size, negative, non-finite, zero sum).
Eigen::VectorXd normalisedWeights(const Eigen::VectorXd& weights, Eigen::Index count);

}  // namespace rigcal::registration

// Per-lidar extrinsic covariance and observability (DESIGN.md "Covariance", "Observability";
// BALM2 section III-G, eq. 43-52).
//
// Every covariance is of the left [+] tangent [rx ry rz tx ty tz] (rad, m) in the base frame:
// T_true = T_est [+] d. The marginal of one extrinsic is taken over all base poses and the other
// extrinsics through the Schur complement of the joint information.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "rigcal/core/calibration_result.h"
#include "rigcal/core/rig.h"

namespace rigcal {

struct CovarianceSettings {
  /// Limits of a trustworthy extrinsic: a 1-sigma above either makes the lidar `degenerate`.
  double max_stddev_rotation_deg = 0.1;   ///< [deg]
  double max_stddev_translation_m = 0.01; ///< [m]
  /// Eigenvalues of the limit-scaled information below this fraction of the largest are
  /// unobservable. Measured: unobservable directions (field, corridor) sit at <= 4e-7 of the top,
  /// the weakest observable direction of healthy sweeps and of the degenerate scenes at >= 4e-4.
  double relative_eigen_floor = 1e-5;
  /// True when both limits are > 0 and the floor is in [0, 1); else false with the field and the
  /// value in *why.
  bool isValid(std::string* why = nullptr) const;
};

/// Variance of a direction the data does not constrain at all, in units of the squared limit.
inline constexpr double kUnobservableVariance = 1e6;

/// Covariance of all free blocks from their information, in the parameterisation scaled by the
/// limits (each block's [rot; trans] divided by the rotation / translation limit) so that rotation
/// and translation are compared fairly: scaled eigenvalues below relative_eigen_floor times the
/// largest are unobservable directions and get variance kUnobservableVariance (scaled units,
/// i.e. a 1-sigma of 1000 times the limit). The marginal of one block over everything else is
/// its 6x6 diagonal block (Schur complement of the joint information).
Eigen::MatrixXd covarianceFromInformation(const Eigen::MatrixXd& information,
                                          const CovarianceSettings& settings = {});

/// Covariance of the trailing parameters [first, n) of `information` (the extrinsics of the rig
/// layout) with the leading ones (the poses) marginalised exactly first: the Schur complement
/// S = H_ee - H_ep H_pp^+ H_pe, H_pp^+ the pseudo-inverse (a pose direction the data does not
/// constrain at all has no coupling to the extrinsics either, so dropping it is exact), then
/// covarianceFromInformation(S). The unobservability floor thus applies to what the data says of
/// the extrinsics, not to the pose directions a narrow base lidar leaves weak. (n - first) square.
Eigen::MatrixXd marginalCovarianceFromInformation(const Eigen::MatrixXd& information, Eigen::Index first,
                                                  const CovarianceSettings& settings = {});

/// Covariance of every free extrinsic of a rig problem at a state, the poses marginalised first
/// (marginalCovarianceFromInformation): the Laplace form, and at the solution also the empirical
/// sandwich and eq. 52's point-noise sandwich, reported as the covering of the three (the Laplace
/// form alone is optimistic where the error is not isotropic point noise of the given level:
/// association at voxel cuts, the range/angle noise of far points; the empirical sandwich alone
/// is a sample estimate). Call problem.updateWeights(state) first. block(k) / joint(a, b)
/// address lidars; a fixed extrinsic (the base) has none.
/// Sandwich covariance H^-1 B H^-1 of the same trailing parameters with the poses eliminated first:
/// S^-1 P B P^T S^-1, S the Schur complement above, P = [-H_ep H_pp^+, I] (the linearised error of
/// the extrinsics is -S^-1 P g for a gradient g on all blocks); unobservable directions as above.
/// `hessian` and `meat` (n x n) in the same scaling. Two meats are used:
/// - the empirical (cluster-robust) one, G = sum_i g_i g_i^T over the features' own gradients at
///   the solution (RigProblem::linearize gradient_outer, with the information scaling): under the
///   point-noise model E[G] = information, so it agrees with the Laplace form; what else moves a
///   feature (association at voxel cuts, planes that are not quite planes) shows in the spread;
/// - BALM2 eq. 52's B = sum_c L_c Sigma_c L_c^T from the per-point noise model (sandwichMeat), with
///   the unscaled Hessian.
Eigen::MatrixXd marginalSandwich(const Eigen::MatrixXd& hessian, const Eigen::MatrixXd& meat,
                                 Eigen::Index first, const CovarianceSettings& settings = {});

/// The covariance that covers both A and B (A positive definite, B positive semi-definite): in
/// the basis that diagonalises both, the larger variance of the two on each axis. It is >= A and
/// >= B, and equals A where B is smaller in every direction.
Eigen::MatrixXd coveringCovariance(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B);

struct ExtrinsicCovariance {
  Eigen::MatrixXd covariance;  ///< reported: the free extrinsic blocks in lidar order
  Eigen::MatrixXd laplace;     ///< Laplace form (poses marginalised first)
  Eigen::MatrixXd empirical;   ///< empirical sandwich (empty unless at_solution)
  Eigen::MatrixXd model;       ///< eq. 52 sandwich from the point-noise model (empty unless at_solution)
  std::vector<int> index;      ///< per lidar, its first row in covariance, -1 when fixed
  Mat6 block(int k) const;
  Eigen::Matrix<double, 12, 12> joint(int a, int b) const;
};
ExtrinsicCovariance extrinsicCovariance(const RigProblem& problem, const RigState& state,
                                        const CovarianceSettings& settings = {}, bool at_solution = true);

/// The 6x6 block of a covariance at parameter index `index`.
Mat6 marginalBlock(const Eigen::MatrixXd& covariance, int index);

/// Joint 12x12 covariance of the blocks at index_a and index_b.
Eigen::Matrix<double, 12, 12> jointBlock(const Eigen::MatrixXd& covariance, int index_a, int index_b);

/// Covariance of T_a_b = T_B_a^-1 T_B_b (left [+] in frame a) from the joint covariance of the two
/// extrinsics (blocks a then b, each left [+] in B). First order: d_ab = Ad(T_B_a^-1) (e_b - e_a).
Mat6 relativeCovariance(const SE3& T_B_a, const Eigen::Matrix<double, 12, 12>& joint);

/// Observability of one extrinsic from its covariance against the limits.
Observability analyseObservability(const Mat6& covariance, const CovarianceSettings& settings);

}  // namespace rigcal

// Generalised n-D rigid registration through the Cayley transform, with covariance
// (Wu et al., "Generalized n-Dimensional Rigid Registration: Theory and Applications",
// IEEE T-Cyb 2023, eq. 4-17, 30-41).
//
// Problem (eq. 3): min over R in SO(n), t of sum_i w_i ||b_i - R r_i - t||^2 (w normalised), with
// b_i the target and r_i the source points (columns), so the result maps source into target.
// With R = (I + G)^-1 (I - G) (eq. 4) the centred problem becomes linear in the n(n-1)/2
// entries g of the skew G (eq. 10-16), solved in closed form.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "rigcal/core/registration/rigid3.h"

namespace rigcal::registration {

enum class CayleySolve {
  /// g = H^-1 v on the dense m x m normal equations (eq. 15-16, m = n(n-1)/2), H assembled in
  /// O(n^4) from the n x n moment sum w x x^T (eq. 21) and factorised by LDLT; pseudo-inverse
  /// (section D) through an eigen-decomposition of H when LDLT reports it singular. O(m^3) = O(n^6).
  kDenseNormalEquations,
  /// The same normal equations are G M + M G = E - E^T (M = sum w x x^T, E = sum w d x^T), a
  /// Lyapunov equation; in the eigenbasis M = U L U^T it is diagonal:
  /// (U^T G U)_jk = (U^T (E - E^T) U)_jk / (l_j + l_k). One n x n symmetric eigen-decomposition,
  /// O(n^3). H's eigenvalues are exactly l_j + l_k, so dropping pairs below the threshold is the
  /// Moore-Penrose solution of section D. Default (see docs/registration.md for the derivation).
  kLyapunov,
};

struct CayleySettings {
  CayleySolve solve = CayleySolve::kLyapunov;
  /// false: no centring and t = 0 (rotation about the origin; eq. 49-51 orthonormalisation).
  bool estimate_translation = true;
  /// The linear solution (eq. 15) minimises the algebraic error of eq. 10, not eq. 3; re-solving
  /// on the rotated source R r converges to the exact least-squares optimum (the fixed point
  /// g = 0 is the Procrustes optimality condition: sum w R r~ b~^T symmetric). 0 = the paper's
  /// one-shot solution. Convergence is fast (2-5 steps to 1e-16, also from half-turns) [iterations].
  int max_refinements = 10;
  /// Stop refining once ||g||_inf of a step is below this [-] (g ~ tan(angle/2)).
  double refinement_tolerance = 1e-15;
  /// Eigenvalues of H below this times its largest are treated as zero (pseudo-inverse) [-].
  double singular_tolerance = 1e-12;
};

/// Per-point noise of the inputs: either one n x n covariance shared by all points or one per
/// point [m^2]; an empty vector means noise-free.
struct CayleyPointCovariance {
  std::vector<Eigen::MatrixXd> target;  ///< Sigma_b_i
  std::vector<Eigen::MatrixXd> source;  ///< Sigma_r_i
};

struct CayleyResult {
  Eigen::MatrixXd R;  ///< R_target_source, n x n in SO(n)
  Eigen::VectorXd t;  ///< t_target_source, n [m]
  Eigen::VectorXd g;  ///< Cayley vector of the last linear solve (eq. 12 ordering)
  Status status = Status::kInvalidInput;
  int refinements = 0;            ///< extra solves after the first
  bool pseudo_inverse = false;    ///< H was singular (section D)
  int rank_deficiency = 0;        ///< eigenvalues of H dropped by the pseudo-inverse
  // Covariances, present when point covariances were given:
  Eigen::MatrixXd cov_g;         ///< m x m, eq. 30-37 (of the last solve)
  Eigen::MatrixXd cov_R_paper;   ///< n x n, <dR dR^T> of eq. 40
  /// (m + n) x (m + n) covariance of d = [w; d_t] with R_true = Exp(w^) R, t_true = Exp(w^) t + d_t
  /// (the left [+] of DESIGN.md generalised to n-D; w in the eq. 12 ordering, see skewFromVector).
  /// The t block is the first-order form behind eq. 41 including the cross terms eq. 41 drops.
  Eigen::MatrixXd cov_tangent;
};

/// The n x n skew matrix of eq. 12: G(i, j) = g_k, G(j, i) = -g_k for the k-th pair i < j in
/// row-major order ((0,1), (0,2), .., (0,n-1), (1,2), ..).
Eigen::MatrixXd skewFromVector(const Eigen::VectorXd& g, int n);
Eigen::VectorXd vectorFromSkew(const Eigen::MatrixXd& G);  ///< inverse (uses the upper triangle)
/// P_n(x) of eq. 20: G(g) x = P_n(x) g, n x n(n-1)/2.
Eigen::MatrixXd cayleyP(const Eigen::VectorXd& x);
/// The Cayley transform R = (I + G)^-1 (I - G) (eq. 4/17).
Eigen::MatrixXd cayleyRotation(const Eigen::MatrixXd& G);

/// Registers source onto target (n x N each, n >= 2). weights: empty = equal. cov: optional.
CayleyResult cayleyRegistration(const Eigen::MatrixXd& source, const Eigen::MatrixXd& target,
                                const Eigen::VectorXd& weights = Eigen::VectorXd(),
                                const CayleySettings& settings = {},
                                const CayleyPointCovariance* cov = nullptr);

/// For n = 3: the so(3) vector phi (hat(phi) = W) of an eq. 12-ordered w, and the 6 x 6
/// covariance of cov_tangent in DESIGN.md's [rotation; translation] tangent (left [+]).
Vec3 so3FromCayleyOrder(const Eigen::Vector3d& w);
Mat6 designCovariance3(const CayleyResult& result);

}  // namespace rigcal::registration

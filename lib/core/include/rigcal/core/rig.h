// The rig bundle adjustment problem (BALM2 eq. 54): every (keyframe j, lidar k) cluster enters
// through the virtual pose G(j,k) = T_W_B(j) * T_B_Lk; base poses and extrinsics are solved jointly.
//
// State: T_W_B(j) for j = 0..M-1 (T_W_B(gauge) fixed, Theorem 3) and T_B_L(k) for k = 0..K-1
// (lidar 0 is the base, T_B_L(0) = I, never free). Every perturbation is the left [+] of DESIGN.md,
// in W for poses and in B for extrinsics. Parameter layout: the free poses in keyframe order,
// then the free extrinsics in lidar order, 6 per block [rot; trans].
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "rigcal/core/observations.h"
#include "rigcal/core/se3.h"
#include "rigcal/core/solver.h"

namespace rigcal {

struct RigState {
  std::vector<SE3> T_W_B;  ///< base pose per keyframe
  std::vector<SE3> T_B_L;  ///< extrinsic per lidar, T_B_L[0] = identity
};

enum class RobustKernel { kNone, kHuber, kCauchy };

/// Robust feature weights on the feature's RMS thickness (sqrt of the mean squared distance to
/// its plane or line) against the noise level, re-weighted at every linearisation (IRLS).
struct RobustSettings {
  RobustKernel kernel = RobustKernel::kHuber;
  double scale = 3.0;  ///< kernel threshold in units of the feature's noise sigma [-]
  /// True when scale > 0 and finite; else false with the field and the value in *why.
  bool isValid(std::string* why = nullptr) const;
};

struct RigProblemSettings {
  /// Which keyframe poses may move (size M, or empty: all). The gauge keyframe never moves.
  std::vector<char> pose_free;
  /// Which extrinsics may move (size K, or empty: all but the base). The base never moves.
  std::vector<char> extrinsic_free;
  /// Which lidars' clusters enter the cost (size K, or empty: all).
  std::vector<char> use_lidar;
  int gauge_keyframe = 0;
  RobustSettings robust;
  /// Noise sigma per lidar [m] (the robust scale and the covariance's sigma); empty: kDefaultRangeSigmaM each.
  std::vector<double> noise_sigma_m;
  int num_threads = 1;  ///< threads for the J/H accumulation (reduction is in a fixed order)
  /// True when gauge_keyframe >= 0, robust is valid, every noise sigma is > 0 and num_threads >= 1;
  /// else false with the field and the value in *why. The sizes of the per-keyframe and per-lidar
  /// vectors are checked by RigProblem, which knows M and K.
  bool isValid(std::string* why = nullptr) const;
};

/// Squared point-to-feature distances split by lidar, from the cluster coordinates (no points).
struct ResidualStats {
  std::vector<double> sum_sq_m2;   ///< per lidar: sum of squared distances [m^2]
  std::vector<double> points;      ///< per lidar: points in used features
  std::vector<int> features;       ///< per lidar: features it observes
  double rms(int k) const;         ///< RMS distance of lidar k [m] (0 without points)
};

/// The left [+] of the step dx on the free blocks of a state: pose_block[j] / ext_block[k] is the
/// block of keyframe j's pose / lidar k's extrinsic in dx (6 parameters each), or -1 when fixed.
/// RigProblem::plus, and the bench's per-point problem with the same layout.
RigState plusFreeBlocks(const RigState& state, const std::vector<int>& pose_block, const std::vector<int>& ext_block,
                        const Eigen::VectorXd& dx);

class RigProblem {
 public:
  RigProblem(const Features& features, int num_keyframes, int num_lidars,
             RigProblemSettings settings);

  int numKeyframes() const { return num_keyframes_; }
  int numLidars() const { return num_lidars_; }
  int numParameters() const { return 6 * num_blocks_; }
  /// First parameter index of keyframe j's pose block, or -1 when fixed.
  int poseIndex(int j) const { return pose_block_[j] < 0 ? -1 : 6 * pose_block_[j]; }
  /// First parameter index of lidar k's extrinsic block, or -1 when fixed.
  int extrinsicIndex(int k) const { return ext_block_[k] < 0 ? -1 : 6 * ext_block_[k]; }
  const RigProblemSettings& settings() const { return settings_; }

  /// Weighted total cost sum_i w_i N_i lambda(A_i) [m^2].
  double cost(const RigState& state) const;

  /// Cost, exact gradient and (when H is given) Hessian of the weighted cost over the free
  /// blocks; the gradient is the same either way. With
  /// information_scaling each feature's terms are also divided by 2 sigma_i^2 (its noise sigma),
  /// which turns H into the Laplace information of the free blocks. gradient_outer, when given,
  /// receives sum_i g_i g_i^T of the features' own (weighted, scaled) gradients g_i: the meat of
  /// the empirical sandwich (covariance.h).
  void linearize(const RigState& state, double* cost, Eigen::VectorXd* J, Eigen::MatrixXd* H,
                 bool information_scaling = false, Eigen::MatrixXd* gradient_outer = nullptr) const;

  /// state [+] dx on every free block.
  RigState plus(const RigState& state, const Eigen::VectorXd& dx) const;

  /// Re-computes the robust weights at the state (IRLS); returns the number of down-weighted features.
  int updateWeights(const RigState& state);
  const std::vector<double>& weights() const { return weights_; }

  /// Per-lidar residual statistics at the state (unweighted).
  ResidualStats residuals(const RigState& state) const;

  /// One feature's used clusters at the state, in W' = W - origin with the origin at the
  /// feature (so raw moments stay small; see featureDerivatives). obs_index: which observations.
  std::vector<PointCluster> worldClusters(const RigState& state, int feature,
                                          std::vector<int>* obs_index = nullptr,
                                          Vec3* origin = nullptr) const;

  const Features& features() const { return features_; }

 private:
  double featureSigma(const Feature& f) const;

  const Features& features_;
  int num_keyframes_;
  int num_lidars_;
  RigProblemSettings settings_;
  std::vector<int> pose_block_;
  std::vector<int> ext_block_;
  int num_blocks_ = 0;
  std::vector<double> weights_;
};

/// LmObjective adapter: owns the state being optimised and re-weights at every linearisation.
class RigObjective : public LmObjective {
 public:
  RigObjective(RigProblem& problem, RigState initial) : problem_(problem), state_(std::move(initial)) {}
  int numParameters() const override { return problem_.numParameters(); }
  void linearize(double* cost, Eigen::VectorXd* J, Eigen::MatrixXd* H) override;
  double costAfter(const Eigen::VectorXd& dx) override;
  void accept(const Eigen::VectorXd& dx) override;
  const RigState& state() const { return state_; }

 private:
  RigProblem& problem_;
  RigState state_;
};

/// Robust weight of a feature of RMS thickness r with noise sigma (kernel of the settings).
double robustWeight(const RobustSettings& settings, double rms_thickness_m, double sigma_m);

/// First derivative of the virtual pose G(j,k) = T_W_B(j) T_B_Lk w.r.t. a left perturbation e of
/// the extrinsic (DESIGN.md "Chain to the rig state"): d_G = M_j e with
/// M_j = [[R_j, 0], [[t_j]x R_j, R_j]] for T_W_B(j) = (R_j, t_j). Chains a pose-space gradient g
/// to the extrinsic as M_j^T g.
Mat6 extrinsicChainJacobian(const SE3& T_W_B);

}  // namespace rigcal

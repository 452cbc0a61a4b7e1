// Does the data hold the trajectory together? (DESIGN.md "Stages"): a keyframe pose is held when
// the features observed by scans of it and of other keyframes pin it, relative to the gauge
// keyframe, in all six directions. A group of keyframes tied to the rest by a few features, or by
// planes of one orientation only (a floor seen across a gap between stops), is pinned inside
// itself but can slide against the rest as a whole: each pose's conditional information (the
// others held) is large, its marginal one is not. The test therefore uses the marginal covariance
// of every free pose with every other free block (poses and extrinsics) marginalised.
#pragma once

#include <string>
#include <vector>

#include "rigcal/core/observations.h"
#include "rigcal/core/rig.h"

namespace rigcal {

struct ConnectivitySettings {
  /// A pose is held when its marginal 1-sigma is within both limits in every direction.
  double max_stddev_rotation_deg = 0.1;   ///< [deg]
  double max_stddev_translation_m = 0.01; ///< [m]
  /// Directions of the limit-scaled information below this fraction of its largest eigenvalue are
  /// unobservable [-]. Round-off level: the test itself is absolute (a scaled eigenvalue below 1
  /// already fails it), the floor only keeps round-off from passing for information. Not
  /// CovarianceSettings' 1e-5: the strongest pose directions of a sweep sit 1e5-1e6 above the
  /// weakest healthy ones.
  double relative_eigen_floor = 1e-12;
};

struct KeyframeConnectivity {
  /// Per keyframe: component of the co-observation graph (keyframes a and b linked when a feature
  /// has clusters from scans of both, any lidar the problem uses); the gauge keyframe's is 0.
  std::vector<int> component;
  int num_components = 0;
  std::vector<char> free;    ///< per keyframe: a free pose block of the problem (tested)
  std::vector<char> pinned;  ///< per keyframe: free and its marginal 1-sigma within the limits
  /// Per keyframe: largest marginal 1-sigma over rotation / translation directions [rad, m]
  /// (0 for poses that are not free).
  std::vector<double> stddev_rotation_rad, stddev_translation_m;
  /// Every keyframe is in the gauge's component and every free pose is pinned.
  bool ok() const;
  /// Maximal runs of consecutive keyframes (by index) that are free but not pinned, or not in the
  /// gauge's component: [first, last] pairs.
  std::vector<std::pair<int, int>> looseGroups() const;
};

/// Components of the co-observation graph over keyframes (union-find over every feature's
/// observations of the lidars with use_lidar set; empty: all). The gauge keyframe's component is 0,
/// the others numbered in order of their first keyframe.
std::vector<int> keyframeComponents(const Features& features, int num_keyframes, int gauge_keyframe,
                                    const std::vector<char>& use_lidar = {});

/// Fisher (Gauss-Newton) information of the free blocks from the point-to-plane residuals of every
/// plane feature at the state, each plane's own parameters (two normal angles, offset) eliminated
/// by the Schur complement, so a feature constrains its scans relative to each other only; weights
/// w_i / sigma_i^2 (robust weight, the feature's noise sigma). Positive semi-definite at any state,
/// unlike the Hessian of the eigenvalue cost, which is indefinite away from the optimum (a
/// perturbed start) and would read there as "not pinned". Edge features are skipped.
Eigen::MatrixXd planeFisherInformation(const RigProblem& problem, const RigState& state);

/// The marginal test of every free pose of the problem at the state: planeFisherInformation (the
/// problem's lidars and robust weights: call problem.updateWeights(state) first), its covariance
/// with the round-off floor (covarianceFromInformation), and per pose the largest eigenvalue of
/// its 6x6 block scaled by the limits: <= 1 is pinned. One dense eigen-decomposition of the free
/// blocks.
KeyframeConnectivity keyframeConnectivity(const RigProblem& problem, const RigState& state,
                                          const ConnectivitySettings& settings = {});

}  // namespace rigcal

// The uncertainty step of `rigcal calibrate` (docs/algorithms.md "Reported covariance"): the terms
// of core/covariance_terms.h measured by warm-started re-solutions of the final joint stage.
#pragma once

#include <Eigen/Core>

#include <functional>
#include <string>
#include <vector>

#include "rigcal/core/covariance_terms.h"
#include "rigcal/core/observations.h"
#include "rigcal/core/rig.h"
#include "rigcal/core/stages.h"

namespace rigcal {

/// Features of the final association with the root voxel size root_size_m and the grid shifted by
/// shift_m (the world moved by -shift_m before the points are binned), at a state, on num_threads
/// threads. Called from several threads at once.
using AssociateVariantFn =
    std::function<Features(const RigState& state, double root_size_m, const Vec3& shift_m, int num_threads)>;

struct UncertaintyTerms {
  /// Each in the layout of ExtrinsicCovariance (free extrinsics, lidar order); empty when off.
  Eigen::MatrixXd jackknife, association, consider;
  int solves = 0;          ///< warm-started re-solutions run
  int linearisations = 0;  ///< Newton steps (jackknife blocks, association variants, consider responses)
  double seconds = 0.0;    ///< wall time of the step [s]
};

/// Runs the re-solutions from `state` (the solution) on `features` (its final association): a
/// reference re-solve (warm-started LM), then from it one damped Newton step per jackknife block,
/// Gauss-Newton steps until converged per association variant (each grid shift at root_size_m,
/// then each root size factor; up to two variants at once over stage.num_threads) and one
/// gradient per lidar and consider parameter. `stage` is the
/// joint stage's settings (the reference's LM iterations are capped at settings.resolve_iterations). index[k]:
/// lidar k's first row in the layout (-1 fixed), n its size.
UncertaintyTerms measureUncertainty(const UncertaintySettings& settings, const Features& features,
                                    const RigState& state, int num_keyframes, int num_lidars,
                                    const StageSettings& stage, double root_size_m,
                                    const AssociateVariantFn& associate, const std::vector<int>& index,
                                    Eigen::Index n);

/// Per lidar, which term dominates its covariance: the largest of the terms' traces in the
/// limit-scaled parameterisation (1 = a 1-sigma at the limit). Terms: point noise, association,
/// scan-to-scan variation (jackknife), sensor intrinsics (consider). Returns "point noise",
/// "association", "scan-to-scan variation" or "sensor intrinsics".
std::string dominantTerm(const Mat6& point_noise, const Mat6& association, const Mat6& jackknife,
                         const Mat6& consider, double max_stddev_rotation_rad, double max_stddev_translation_m);

}  // namespace rigcal

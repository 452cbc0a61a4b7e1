// Noise level per lidar (DESIGN.md "Covariance"): given in the config or estimated
// from the residuals at the solution by the chi-square rule.
//
// With isotropic point noise sigma_k, the squared point-to-feature distances of lidar k sum to
// sigma_k^2 chi^2 with (points_k - dof_k) degrees of freedom, dof_k lidar k's share of the fitted
// parameters, so sigma_k^2 = sum_sq_k / (points_k - dof_k). Shares: a feature's own parameters
// (3 for a plane, 4 for an edge) split over the lidars by their points in it, a free base pose's 6
// by the lidars' points at that keyframe, a free extrinsic's 6 to its lidar.
#pragma once

#include <string>
#include <vector>

#include "rigcal/core/noise_defaults.h"
#include "rigcal/core/rig.h"

namespace rigcal {

enum class NoiseLevelSource { kGiven, kEstimated, kFallback };

inline const char* toString(NoiseLevelSource s) {
  switch (s) {
    case NoiseLevelSource::kGiven: return "given";
    case NoiseLevelSource::kEstimated: return "estimated";
    case NoiseLevelSource::kFallback: return "fallback";
  }
  return "unknown";
}

struct NoiseLevelSettings {
  /// Noise sigma per lidar from the config [m]; empty, or an entry <= 0: estimate that lidar's.
  std::vector<double> given_sigma_m;
  /// Least redundancy (points minus dof share) a lidar needs to be estimated [-]; with fewer
  /// the fallback is used (its relative standard error is about 1 / sqrt(2 redundancy)).
  double min_redundancy = 50.0;
  double fallback_sigma_m = kDefaultRangeSigmaM;  ///< [m] for a lidar neither given nor estimable
  /// True when every given sigma is finite, min_redundancy >= 0 and fallback_sigma_m > 0; else
  /// false with the field and the value in *why.
  bool isValid(std::string* why = nullptr) const;
};

/// Per lidar (index k of the problem): the level used, where it came from, and the statistics.
struct NoiseLevel {
  std::vector<double> sigma_m;            ///< [m]
  std::vector<NoiseLevelSource> source;
  std::vector<double> estimated_sigma_m;  ///< chi-square estimate [m], 0 when not estimable
  std::vector<double> sum_sq_m2;          ///< sum of squared point-to-feature distances [m^2]
  std::vector<double> points;             ///< points in used features [-]
  std::vector<double> dof;                ///< share of the fitted parameters [-]

  bool estimated(int k) const { return source[k] == NoiseLevelSource::kEstimated; }
};

/// Lidar k's share of the fitted parameters (see the header comment), per lidar [-].
std::vector<double> degreesOfFreedomShare(const RigProblem& problem, const RigState& state);

/// The noise level of every lidar at the state (the solution): given where the settings give
/// one, else estimated from RigProblem::residuals, else the fallback.
NoiseLevel estimateNoiseLevel(const RigProblem& problem, const RigState& state,
                              const NoiseLevelSettings& settings = {});

}  // namespace rigcal

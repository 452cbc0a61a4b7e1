#include "rigcal/core/noise_estimate.h"

#include <cmath>

namespace rigcal {

std::vector<double> degreesOfFreedomShare(const RigProblem& problem, const RigState& state) {
  const int K = problem.numLidars(), M = problem.numKeyframes();
  std::vector<double> dof(K, 0.0);
  // points[j][k] of the used features, for the pose shares.
  std::vector<std::vector<double>> at_keyframe(M, std::vector<double>(K, 0.0));
  std::vector<int> idx;
  std::vector<double> in_feature(K);
  for (std::size_t i = 0; i < problem.features().size(); ++i) {
    const auto world = problem.worldClusters(state, static_cast<int>(i), &idx);
    if (world.size() < 2) continue;  // as RigProblem::residuals
    const Feature& f = problem.features()[i];
    std::fill(in_feature.begin(), in_feature.end(), 0.0);
    double n = 0.0;
    for (std::size_t v = 0; v < world.size(); ++v) {
      const auto& c = f.observations[idx[v]];
      in_feature[c.lidar] += world[v].N;
      at_keyframe[c.keyframe][c.lidar] += world[v].N;
      n += world[v].N;
    }
    const double feature_dof = f.kind == FeatureKind::kPlane ? 3.0 : 4.0;  // plane n, d; line
    for (int k = 0; k < K; ++k) dof[k] += feature_dof * in_feature[k] / n;
  }
  for (int j = 0; j < M; ++j) {
    if (problem.poseIndex(j) < 0) continue;
    double n = 0.0;
    for (int k = 0; k < K; ++k) n += at_keyframe[j][k];
    if (n <= 0.0) continue;
    for (int k = 0; k < K; ++k) dof[k] += 6.0 * at_keyframe[j][k] / n;
  }
  for (int k = 0; k < K; ++k)
    if (problem.extrinsicIndex(k) >= 0) dof[k] += 6.0;
  return dof;
}

NoiseLevel estimateNoiseLevel(const RigProblem& problem, const RigState& state,
                              const NoiseLevelSettings& settings) {
  const int K = problem.numLidars();
  const ResidualStats st = problem.residuals(state);
  NoiseLevel out;
  out.dof = degreesOfFreedomShare(problem, state);
  out.sum_sq_m2 = st.sum_sq_m2;
  out.points = st.points;
  out.sigma_m.assign(K, settings.fallback_sigma_m);
  out.source.assign(K, NoiseLevelSource::kFallback);
  out.estimated_sigma_m.assign(K, 0.0);
  for (int k = 0; k < K; ++k) {
    const double redundancy = st.points[k] - out.dof[k];
    if (redundancy >= settings.min_redundancy && redundancy > 0.0)
      out.estimated_sigma_m[k] = std::sqrt(st.sum_sq_m2[k] / redundancy);  // chi-square rule
    const bool given = k < static_cast<int>(settings.given_sigma_m.size()) && settings.given_sigma_m[k] > 0.0;
    if (given) {
      out.sigma_m[k] = settings.given_sigma_m[k];
      out.source[k] = NoiseLevelSource::kGiven;
    } else if (out.estimated_sigma_m[k] > 0.0) {
      out.sigma_m[k] = out.estimated_sigma_m[k];
      out.source[k] = NoiseLevelSource::kEstimated;
    }
  }
  return out;
}

}  // namespace rigcal

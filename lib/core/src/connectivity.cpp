#include "rigcal/core/connectivity.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "rigcal/core/covariance.h"

namespace rigcal {

bool KeyframeConnectivity::ok() const {
  if (num_components > 1) return false;
  for (std::size_t j = 0; j < free.size(); ++j)
    if (free[j] && !pinned[j]) return false;
  return true;
}

std::vector<std::pair<int, int>> KeyframeConnectivity::looseGroups() const {
  std::vector<std::pair<int, int>> out;
  const int M = static_cast<int>(component.size());
  for (int j = 0; j < M; ++j) {
    const bool loose = component[j] != 0 || (free[j] && !pinned[j]);
    if (!loose) continue;
    if (!out.empty() && out.back().second == j - 1) out.back().second = j;
    else out.emplace_back(j, j);
  }
  return out;
}

std::vector<int> keyframeComponents(const Features& features, int M, int gauge,
                                    const std::vector<char>& use_lidar) {
  std::vector<int> parent(M);
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&](int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  for (const auto& f : features) {
    int first = -1;
    for (const auto& o : f.observations) {
      if (!use_lidar.empty() && !use_lidar[o.lidar]) continue;
      if (o.cluster.empty()) continue;
      if (first < 0) first = o.keyframe;
      else parent[find(o.keyframe)] = find(first);
    }
  }
  std::vector<int> id(M, -1), component(M, 0);
  int next = 1;
  id[find(gauge)] = 0;
  for (int j = 0; j < M; ++j) {
    int& c = id[find(j)];
    if (c < 0) c = next++;
    component[j] = c;
  }
  return component;
}

Eigen::MatrixXd planeFisherInformation(const RigProblem& problem, const RigState& state) {
  const int n = problem.numParameters();
  Eigen::MatrixXd info = Eigen::MatrixXd::Zero(n, n);
  const auto& ps = problem.settings();
  std::vector<int> obs_index, local;
  std::vector<Mat6> chain;
  for (std::size_t i = 0; i < problem.features().size(); ++i) {
    const Feature& f = problem.features()[i];
    if (f.kind != FeatureKind::kPlane) continue;
    Vec3 origin;
    const auto world = problem.worldClusters(state, static_cast<int>(i), &obs_index, &origin);
    if (world.size() < 2) continue;
    const PointCluster merged = mergedCluster(world);
    Eigen::SelfAdjointEigenSolver<Mat3> es(merged.scatter());
    const Vec3 nrm = es.eigenvectors().col(0);
    Mat3 Bt = Mat3::Zero();  // rows: the plane's two tangent directions, then 0
    Bt.row(0) = es.eigenvectors().col(1).transpose();
    Bt.row(1) = es.eigenvectors().col(2).transpose();
    const Vec3 e(0.0, 0.0, -1.0);
    const Vec3 m = merged.mean() + origin;
    const Mat3 Ac = -hat(nrm);  // p x n = -[n]x p
    // Distinct free blocks of this feature and, per observation, its (block, chain) pairs.
    std::vector<int> blocks;
    for (int o : obs_index) {
      const auto& c = f.observations[o];
      if (problem.poseIndex(c.keyframe) >= 0) blocks.push_back(problem.poseIndex(c.keyframe));
      if (problem.extrinsicIndex(c.lidar) >= 0) blocks.push_back(problem.extrinsicIndex(c.lidar));
    }
    std::sort(blocks.begin(), blocks.end());
    blocks.erase(std::unique(blocks.begin(), blocks.end()), blocks.end());
    if (blocks.empty()) continue;
    const int nb = static_cast<int>(blocks.size());
    const auto localOf = [&](int index) {
      return static_cast<int>(std::lower_bound(blocks.begin(), blocks.end(), index) - blocks.begin());
    };
    Eigen::MatrixXd Hpp = Eigen::MatrixXd::Zero(6 * nb, 6 * nb);
    Eigen::MatrixXd Hpl = Eigen::MatrixXd::Zero(6 * nb, 3);
    Mat3 Hll = Mat3::Zero();
    double sum_n = 0.0, sum_s2 = 0.0;
    for (std::size_t v = 0; v < world.size(); ++v) {
      const auto& c = f.observations[obs_index[v]];
      const PointCluster& W = world[v];
      const double s = ps.noise_sigma_m[c.lidar];
      sum_n += W.N;
      sum_s2 += W.N * s * s;
      // Moments in W: sum p p^T, sum p (the clusters are in W - origin).
      const Vec3 sv = W.v + W.N * origin;
      const Mat3 P = W.P + W.v * origin.transpose() + origin * W.v.transpose() + W.N * origin * origin.transpose();
      const Mat3 Q = P - sv * m.transpose() - m * sv.transpose() + W.N * m * m.transpose();
      const Vec3 sc = sv - W.N * m;
      // Residual r = n^T (p - m) - d of a point p = Exp(phi) p + t of this scan: d r / d[phi; t] =
      // a = [p x n; n]; d r / d[theta_1, theta_2, d] = b = [Bt (p - m) + e].
      Mat6 F;
      F.topLeftCorner<3, 3>() = Ac * P * Ac.transpose();
      F.topRightCorner<3, 3>() = Ac * sv * nrm.transpose();
      F.bottomLeftCorner<3, 3>() = F.topRightCorner<3, 3>().transpose();
      F.bottomRightCorner<3, 3>() = W.N * nrm * nrm.transpose();
      Eigen::Matrix<double, 6, 3> L;
      L.topRows<3>() = Ac * ((P - sv * m.transpose()) * Bt.transpose() + sv * e.transpose());
      L.bottomRows<3>() = nrm * (sc.transpose() * Bt.transpose() + W.N * e.transpose());
      Hll += Bt * Q * Bt.transpose() + Bt * sc * e.transpose() + e * sc.transpose() * Bt.transpose() +
             W.N * e * e.transpose();
      // The scan's perturbation in terms of the rig blocks: a pose moves G(j,k) by the same [+],
      // an extrinsic by M_j e (first order).
      local.clear();
      chain.clear();
      if (problem.poseIndex(c.keyframe) >= 0) {
        local.push_back(localOf(problem.poseIndex(c.keyframe)));
        chain.push_back(Mat6::Identity());
      }
      if (problem.extrinsicIndex(c.lidar) >= 0) {
        local.push_back(localOf(problem.extrinsicIndex(c.lidar)));
        chain.push_back(extrinsicChainJacobian(state.T_W_B[c.keyframe]));
      }
      for (std::size_t x = 0; x < local.size(); ++x) {
        Hpl.middleRows<6>(6 * local[x]) += chain[x].transpose() * L;
        for (std::size_t y = 0; y < local.size(); ++y)
          Hpp.block<6, 6>(6 * local[x], 6 * local[y]) += chain[x].transpose() * F * chain[y];
      }
    }
    // The plane is a nuisance: eliminate it (Schur complement), so the feature only constrains the
    // scans relative to each other.
    const Eigen::LDLT<Mat3> ldlt(Hll);
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) continue;
    const Eigen::MatrixXd Hf = Hpp - Hpl * ldlt.solve(Hpl.transpose());
    const double sigma = sum_n > 0.0 ? std::sqrt(sum_s2 / sum_n) : 0.02;
    const double w = problem.weights()[i] / (sigma * sigma);
    for (int a = 0; a < nb; ++a)
      for (int b = 0; b < nb; ++b) info.block<6, 6>(blocks[a], blocks[b]) += w * Hf.block<6, 6>(6 * a, 6 * b);
  }
  return 0.5 * (info + info.transpose());
}

KeyframeConnectivity keyframeConnectivity(const RigProblem& problem, const RigState& state,
                                          const ConnectivitySettings& s) {
  const int M = problem.numKeyframes();
  KeyframeConnectivity out;
  out.component = keyframeComponents(problem.features(), M, problem.settings().gauge_keyframe,
                                     problem.settings().use_lidar);
  out.num_components = 1 + *std::max_element(out.component.begin(), out.component.end());
  out.free.assign(M, 0);
  out.pinned.assign(M, 0);
  out.stddev_rotation_rad.assign(M, 0.0);
  out.stddev_translation_m.assign(M, 0.0);
  if (problem.numParameters() == 0) return out;
  CovarianceSettings cs;
  cs.max_stddev_rotation_deg = s.max_stddev_rotation_deg;
  cs.max_stddev_translation_m = s.max_stddev_translation_m;
  cs.relative_eigen_floor = s.relative_eigen_floor;
  // Marginal covariance of every free block: the diagonal blocks of the (floored) inverse.
  const Eigen::MatrixXd cov = covarianceFromInformation(planeFisherInformation(problem, state), cs);
  Vec6 inv_lim;
  inv_lim << Vec3::Constant(180.0 / (M_PI * s.max_stddev_rotation_deg)),
      Vec3::Constant(1.0 / s.max_stddev_translation_m);
  for (int j = 0; j < M; ++j) {
    const int i = problem.poseIndex(j);
    if (i < 0) continue;
    out.free[j] = 1;
    const Mat6 C = cov.block<6, 6>(i, i);
    const auto top = [](const Mat3& A) {
      return std::sqrt(std::max(0.0, Eigen::SelfAdjointEigenSolver<Mat3>(A, Eigen::EigenvaluesOnly).eigenvalues()(2)));
    };
    out.stddev_rotation_rad[j] = top(C.topLeftCorner<3, 3>());
    out.stddev_translation_m[j] = top(C.bottomRightCorner<3, 3>());
    const Mat6 S = inv_lim.asDiagonal() * C * inv_lim.asDiagonal();
    out.pinned[j] = Eigen::SelfAdjointEigenSolver<Mat6>(S, Eigen::EigenvaluesOnly).eigenvalues()(5) <= 1.0;
  }
  return out;
}

}  // namespace rigcal

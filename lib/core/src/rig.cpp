#include "rigcal/core/rig.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

#include "rigcal/core/cost.h"
#include "rigcal/core/error.h"
#include "rigcal/core/noise_defaults.h"
#include "rigcal/core/parallel.h"

namespace rigcal {

double ResidualStats::rms(int k) const {
  return points[k] > 0.0 ? std::sqrt(sum_sq_m2[k] / points[k]) : 0.0;
}

double robustWeight(const RobustSettings& s, double r, double sigma) {
  const double c = s.scale * sigma;
  switch (s.kernel) {
    case RobustKernel::kNone: return 1.0;
    case RobustKernel::kHuber: return r <= c ? 1.0 : c / r;
    case RobustKernel::kCauchy: return 1.0 / (1.0 + (r / c) * (r / c));
  }
  return 1.0;
}

Mat6 extrinsicChainJacobian(const SE3& T_W_B) {
  const Mat3& R = T_W_B.linear();
  Mat6 M = Mat6::Zero();
  M.topLeftCorner<3, 3>() = R;
  M.bottomLeftCorner<3, 3>() = hat(Vec3(T_W_B.translation())) * R;
  M.bottomRightCorner<3, 3>() = R;
  return M;
}

RigProblem::RigProblem(const Features& features, int num_keyframes, int num_lidars,
                       RigProblemSettings settings)
    : features_(features), num_keyframes_(num_keyframes), num_lidars_(num_lidars),
      settings_(std::move(settings)) {
  auto& s = settings_;
  if (s.pose_free.empty()) s.pose_free.assign(num_keyframes_, 1);
  if (s.extrinsic_free.empty()) s.extrinsic_free.assign(num_lidars_, 1);
  if (s.use_lidar.empty()) s.use_lidar.assign(num_lidars_, 1);
  if (s.noise_sigma_m.empty()) s.noise_sigma_m.assign(num_lidars_, kDefaultRangeSigmaM);
  s.num_threads = std::max(1, s.num_threads);
  const auto sized = [](const auto& v, int n) { return static_cast<int>(v.size()) >= n; };
  if (std::string why; !s.isValid(&why)) throw Error(ErrorKind::kUsage, "invalid settings: " + why);
  if (!sized(s.pose_free, num_keyframes_) || !sized(s.extrinsic_free, num_lidars_) || !sized(s.use_lidar, num_lidars_) ||
      !sized(s.noise_sigma_m, num_lidars_))
    throw Error(ErrorKind::kUsage, "invalid settings: pose_free needs an entry per keyframe (" +
                                       std::to_string(num_keyframes_) + "), extrinsic_free, use_lidar and noise_sigma_m one per lidar (" +
                                       std::to_string(num_lidars_) + ")");
  pose_block_.assign(num_keyframes_, -1);
  ext_block_.assign(num_lidars_, -1);
  for (int j = 0; j < num_keyframes_; ++j)
    if (s.pose_free[j] && j != s.gauge_keyframe) pose_block_[j] = num_blocks_++;
  for (int k = 1; k < num_lidars_; ++k)
    if (s.extrinsic_free[k]) ext_block_[k] = num_blocks_++;
  weights_.assign(features_.size(), 1.0);
}

std::vector<PointCluster> RigProblem::worldClusters(const RigState& state, int i,
                                                    std::vector<int>* obs_index,
                                                    Vec3* origin_out) const {
  std::vector<PointCluster> world;
  const auto& obs = features_[i].observations;
  world.reserve(obs.size());
  if (obs_index) obs_index->clear();
  bool have_origin = false;
  Vec3 origin = Vec3::Zero();
  for (std::size_t o = 0; o < obs.size(); ++o) {
    const auto& c = obs[o];
    if (!settings_.use_lidar[c.lidar] || c.cluster.empty()) continue;
    // Theorem 1 with the virtual pose G(j,k) = T_W_B(j) T_B_Lk (eq. 54), moved to W - origin.
    SE3 G = state.T_W_B[c.keyframe] * state.T_B_L[c.lidar];
    if (!have_origin) {
      origin = G * c.cluster.mean();
      have_origin = true;
    }
    G.translation() -= origin;
    world.push_back(c.cluster.transformed(G));
    if (obs_index) obs_index->push_back(static_cast<int>(o));
  }
  if (origin_out) *origin_out = origin;
  return world;
}

double RigProblem::featureSigma(const Feature& f) const {
  double n = 0.0, s2 = 0.0;
  for (const auto& c : f.observations) {
    if (!settings_.use_lidar[c.lidar]) continue;
    const double s = settings_.noise_sigma_m[c.lidar];
    n += c.cluster.N;
    s2 += c.cluster.N * s * s;
  }
  return n > 0.0 ? std::sqrt(s2 / n) : kDefaultRangeSigmaM;
}

double RigProblem::cost(const RigState& state) const {
  const int n = static_cast<int>(features_.size());
  std::vector<double> part(kReductionParts, 0.0);
  parallelRanges(n, kReductionParts, settings_.num_threads, [&](int p, int b, int e) {
    double sum = 0.0;
    for (int i = b; i < e; ++i) {
      const auto world = worldClusters(state, i);
      if (world.size() < 2) continue;
      const PointCluster merged = mergedCluster(world);
      sum += weights_[i] * featureCost(features_[i].kind, merged);
    }
    part[p] = sum;
  });
  double total = 0.0;
  for (double v : part) total += v;
  return total;
}

int RigProblem::updateWeights(const RigState& state) {
  int down = 0;
  for (std::size_t i = 0; i < features_.size(); ++i) {
    const auto world = worldClusters(state, static_cast<int>(i));
    if (world.size() < 2) continue;
    const PointCluster merged = mergedCluster(world);
    const double r = std::sqrt(std::max(0.0, featureCost(features_[i].kind, merged)) / merged.N);
    weights_[i] = robustWeight(settings_.robust, r, featureSigma(features_[i]));
    if (weights_[i] < 1.0) ++down;
  }
  return down;
}

namespace {

struct Partial {
  double cost = 0.0;
  Eigen::VectorXd J;
  Eigen::MatrixXd H;
  Eigen::MatrixXd G;  ///< sum of the features' gradient outer products, when asked for
};

}  // namespace

void RigProblem::linearize(const RigState& state, double* cost, Eigen::VectorXd* J,
                           Eigen::MatrixXd* H, bool information_scaling,
                           Eigen::MatrixXd* gradient_outer) const {
  const int n = numParameters();
  const int nf = static_cast<int>(features_.size());
  // Fewer parts for small problems: each part holds a dense n x n Hessian.
  const int num_parts = std::max(1, std::min(kReductionParts, nf / 8));
  std::vector<Partial> parts(num_parts);
  parallelRanges(nf, num_parts, settings_.num_threads, [&](int p, int b, int e) {
    Partial& out = parts[p];
    out.J = Eigen::VectorXd::Zero(n);
    if (H) out.H = Eigen::MatrixXd::Zero(n, n);
    if (gradient_outer) out.G = Eigen::MatrixXd::Zero(n, n);
    std::vector<int> local_of_block(num_blocks_, -1);
    std::vector<int> blocks;
    std::vector<int> obs_index;
    for (int i = b; i < e; ++i) {
      Vec3 origin;
      const auto world = worldClusters(state, i, &obs_index, &origin);
      if (world.size() < 2) continue;
      const Feature& f = features_[i];
      // Without H only J is needed; featureDerivatives computes it the same way either way.
      const FeatureDerivatives d = featureDerivatives(f.kind, world, H != nullptr, origin);
      double w = weights_[i];
      out.cost += w * d.cost;
      if (information_scaling) {
        const double sigma = featureSigma(f);
        w /= 2.0 * sigma * sigma;
      }

      blocks.clear();
      for (int o : obs_index) {
        const auto& c = f.observations[o];
        if (pose_block_[c.keyframe] >= 0) blocks.push_back(pose_block_[c.keyframe]);
        if (ext_block_[c.lidar] >= 0) blocks.push_back(ext_block_[c.lidar]);
      }
      std::sort(blocks.begin(), blocks.end());
      blocks.erase(std::unique(blocks.begin(), blocks.end()), blocks.end());
      if (blocks.empty()) continue;
      for (std::size_t a = 0; a < blocks.size(); ++a) local_of_block[blocks[a]] = static_cast<int>(a);
      const int nl = 6 * static_cast<int>(blocks.size());
      const int r = static_cast<int>(d.s.size());
      Eigen::VectorXd Jt = Eigen::VectorXd::Zero(nl);
      Eigen::MatrixXd Ut, Ht;
      if (H) {
        Ut = Eigen::MatrixXd::Zero(nl, r);
        Ht = Eigen::MatrixXd::Zero(nl, nl);
      }

      for (std::size_t v = 0; v < obs_index.size(); ++v) {
        const auto& c = f.observations[obs_index[v]];
        const int pb = pose_block_[c.keyframe], eb = ext_block_[c.lidar];
        const int lp = pb >= 0 ? 6 * local_of_block[pb] : -1;
        const int le = eb >= 0 ? 6 * local_of_block[eb] : -1;
        const Vec6 g = d.J.segment<6>(6 * v);
        // A pose perturbation is the same [+] of G(j,k). Extrinsic perturbation e of T_B_Lk moves
        // G(j,k) by d_r = R_j e_r, d_t = R_j e_t + t_j - Exp(R_j e_r) t_j (DESIGN.md "Chain to the
        // rig state"); first derivative M_j = [[R_j, 0], [[t_j]x R_j, R_j]].
        if (lp >= 0) Jt.segment<6>(lp) += g;
        const Mat6 M = le >= 0 ? extrinsicChainJacobian(state.T_W_B[c.keyframe]) : Mat6(Mat6::Zero());
        if (le >= 0) Jt.segment<6>(le) += M.transpose() * g;
        if (!H) continue;
        const auto Uv = d.U.middleRows(6 * v, 6);
        const Mat6& Dv = d.D[v];
        if (lp >= 0) {
          Ut.middleRows(lp, 6) += Uv;
          Ht.block<6, 6>(lp, lp) += Dv;
        }
        if (le < 0) continue;
        const Mat3& R = state.T_W_B[c.keyframe].linear();
        const Vec3 t = state.T_W_B[c.keyframe].translation();
        const Vec3 g_r = g.head<3>(), g_t = g.tail<3>();
        Ut.middleRows(le, 6) += M.transpose() * Uv;
        Mat6 Hee = M.transpose() * Dv * M;
        // Second order of -Exp(R e_r) t_j: d^2/dphi^2 of -g_t^T (1/2)[phi]x^2 t = -(t g_t^T + g_t t^T)/2 + (g_t.t) I.
        const Mat3 S2 = -0.5 * (t * g_t.transpose() + g_t * t.transpose()) + g_t.dot(t) * Mat3::Identity();
        Hee.topLeftCorner<3, 3>() += R.transpose() * S2 * R;
        Ht.block<6, 6>(le, le) += Hee;
        if (lp < 0) continue;
        // Mixed pose-extrinsic second order: composing the two left perturbations on one G,
        // E(delta) E(d(e)): rotation by BCH (1/2 delta_r x d_r), translation delta_r x d_t.
        Mat6 Hpe = Dv * M;
        Hpe.topLeftCorner<3, 3>() += -0.5 * hat(g_r) * R - hat(g_t) * hat(t) * R;
        Hpe.topRightCorner<3, 3>() += -hat(g_t) * R;
        Ht.block<6, 6>(lp, le) += Hpe;
        Ht.block<6, 6>(le, lp) += Hpe.transpose();
      }
      if (H) Ht.noalias() += Ut * d.s.asDiagonal() * Ut.transpose();

      for (std::size_t a = 0; a < blocks.size(); ++a) {
        const int ga = 6 * blocks[a];
        out.J.segment<6>(ga) += w * Jt.segment<6>(6 * a);
        for (std::size_t bb = 0; bb < blocks.size(); ++bb) {
          if (H) out.H.block<6, 6>(ga, 6 * blocks[bb]) += w * Ht.block<6, 6>(6 * a, 6 * bb);
          if (gradient_outer)
            out.G.block<6, 6>(ga, 6 * blocks[bb]) +=
                (w * w) * Jt.segment<6>(6 * a) * Jt.segment<6>(6 * bb).transpose();
        }
      }
      for (int blk : blocks) local_of_block[blk] = -1;
    }
  });
  *cost = 0.0;
  *J = Eigen::VectorXd::Zero(n);
  if (H) *H = Eigen::MatrixXd::Zero(n, n);
  if (gradient_outer) *gradient_outer = Eigen::MatrixXd::Zero(n, n);
  for (const auto& p : parts) {  // fixed order: identical for every thread count
    *cost += p.cost;
    if (p.J.size() == n) {
      *J += p.J;
      if (H) *H += p.H;
      if (gradient_outer) *gradient_outer += p.G;
    }
  }
}

RigState plusFreeBlocks(const RigState& state, const std::vector<int>& pose_block, const std::vector<int>& ext_block,
                        const Eigen::VectorXd& dx) {
  RigState out = state;
  for (std::size_t j = 0; j < pose_block.size(); ++j)
    if (pose_block[j] >= 0) out.T_W_B[j] = boxplus(state.T_W_B[j], dx.segment<6>(6 * pose_block[j]));
  for (std::size_t k = 0; k < ext_block.size(); ++k)
    if (ext_block[k] >= 0) out.T_B_L[k] = boxplus(state.T_B_L[k], dx.segment<6>(6 * ext_block[k]));
  return out;
}

RigState RigProblem::plus(const RigState& state, const Eigen::VectorXd& dx) const {
  return plusFreeBlocks(state, pose_block_, ext_block_, dx);
}

ResidualStats RigProblem::residuals(const RigState& state) const {
  ResidualStats st;
  st.sum_sq_m2.assign(num_lidars_, 0.0);
  st.points.assign(num_lidars_, 0.0);
  st.features.assign(num_lidars_, 0);
  std::vector<int> idx;
  for (std::size_t i = 0; i < features_.size(); ++i) {
    const auto world = worldClusters(state, static_cast<int>(i), &idx);
    if (world.size() < 2) continue;
    const PointCluster merged = mergedCluster(world);
    Eigen::SelfAdjointEigenSolver<Mat3> es(merged.scatter());
    const Vec3 m = merged.mean();
    const int nS = features_[i].kind == FeatureKind::kPlane ? 1 : 2;
    std::vector<char> seen(num_lidars_, 0);
    for (std::size_t v = 0; v < world.size(); ++v) {
      const auto& W = world[v];
      // sum over the cluster's points of (u . (p - m))^2, from its coordinate.
      const Mat3 S = W.P - W.v * m.transpose() - m * W.v.transpose() + W.N * m * m.transpose();
      double d2 = 0.0;
      for (int l = 0; l < nS; ++l) d2 += es.eigenvectors().col(l).dot(S * es.eigenvectors().col(l));
      const int k = features_[i].observations[idx[v]].lidar;
      st.sum_sq_m2[k] += std::max(0.0, d2);
      st.points[k] += W.N;
      seen[k] = 1;
    }
    for (int k = 0; k < num_lidars_; ++k) st.features[k] += seen[k];
  }
  return st;
}

void RigObjective::linearize(double* cost, Eigen::VectorXd* J, Eigen::MatrixXd* H) {
  problem_.updateWeights(state_);
  problem_.linearize(state_, cost, J, H);
}

double RigObjective::costAfter(const Eigen::VectorXd& dx) {
  return problem_.cost(problem_.plus(state_, dx));
}

void RigObjective::accept(const Eigen::VectorXd& dx) { state_ = problem_.plus(state_, dx); }

}  // namespace rigcal

#include "rigcal/core/covariance_sandwich.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

#include "rigcal/core/cost.h"
#include "rigcal/core/parallel.h"
#include "covariance_scaling.h"

namespace rigcal {

namespace {

using Mat9 = Eigen::Matrix<double, 9, 9>;
using Mat69 = Eigen::Matrix<double, 6, 9>;

// The symmetric perturbation of entry r of c = [vech(P); v] (eq. 132, Lemma 3's E_kl).
void basisPerturbation(int r, Mat3* dP, Vec3* dv) {
  dP->setZero();
  dv->setZero();
  if (r >= 6) {
    (*dv)(r - 6) = 1.0;
    return;
  }
  const int a = kVechRow[r], b = kVechCol[r];
  (*dP)(a, b) = 1.0;
  (*dP)(b, a) = 1.0;
}

Eigen::Matrix<double, 9, 1> vechOf(const Mat3& dP, const Vec3& dv) {
  Eigen::Matrix<double, 9, 1> c;
  for (int r = 0; r < 6; ++r) c(r) = dP(kVechRow[r], kVechCol[r]);
  c.tail<3>() = dv;
  return c;
}

// T_c: the linear map of a coordinate error from the lidar frame to the frame of G (Theorem 1,
// W = G C G^T with N fixed): dP_W = R dP R^T + R dv t^T + t dv^T R^T, dv_W = R dv.
Mat9 coordinateTransform(const SE3& G) {
  const Mat3& R = G.linear();
  const Vec3 t = G.translation();
  Mat9 T;
  for (int r = 0; r < 9; ++r) {
    Mat3 dP;
    Vec3 dv;
    basisPerturbation(r, &dP, &dv);
    const Vec3 Rdv = R * dv;
    T.col(r) = vechOf(R * dP * R.transpose() + Rdv * t.transpose() + t * Rdv.transpose(), Rdv);
  }
  return T;
}

// Derivatives of one feature's per-pose gradient g_q (cost.cpp, eq. 30 written per pose; left
// perturbations in W, unshifted) with respect to its world clusters W' (frame W - origin):
//   dg_q / dW'_c = [q == c] direct_q + merged_q,
// direct_q the derivative through W'_q with the merged cluster held, merged_q the derivative
// through the merged cluster (P, v) (its eigenvectors and mean), the same for every c since the
// merged cluster is the sum (Theorem 2). This is eq. 141-146 split into its two sources.
struct FeatureGradientJacobian {
  std::vector<Mat69> direct;
  std::vector<Mat69> merged;
};

FeatureGradientJacobian featureGradientJacobian(FeatureKind kind, const std::vector<PointCluster>& world,
                                                const Vec3& origin) {
  // For l in S, u = u_l of A(merged), with uv = u . v of the merged cluster:
  //   g_r,q = 2 (P_q u) x u - (2/N) uv (v_q x u),   g_t,q = 2 (v_q . u) u - (2/N) uv N_q u.
  // Direct (dP_q, dv_q): 2 (dP u) x u - (2/N) uv (dv x u); 2 (dv . u) u.
  // Merged (dP, dv): through v and through du_l = sum_{k not in S} u_k (u_k^T dA u_l) / (l_l - l_k)
  // (eq. 144), dA = dP / N - (dv v^T + v dv^T) / N^2. Pairs inside S are left out: g is linear
  // in the projector sum_{l in S} u_l u_l^T, which rotations inside S leave unchanged.
  const int V = static_cast<int>(world.size());
  FeatureGradientJacobian out;
  out.direct.assign(V, Mat69::Zero());
  out.merged.assign(V, Mat69::Zero());
  const PointCluster m = mergedCluster(world);
  const double N = m.N;
  Eigen::SelfAdjointEigenSolver<Mat3> es(m.scatter());
  const Vec3 lambda = es.eigenvalues();
  const Mat3 U = es.eigenvectors();
  const int nS = kind == FeatureKind::kPlane ? 1 : 2;
  const double gap_floor = kRepeatedEigenvalueGap * std::max(std::abs(lambda(2)), 1e-300);
  for (int r = 0; r < 9; ++r) {
    Mat3 dP;
    Vec3 dv;
    basisPerturbation(r, &dP, &dv);
    const Mat3 dA = dP / N - (dv * m.v.transpose() + m.v * dv.transpose()) / (N * N);
    for (int l = 0; l < nS; ++l) {
      const Vec3 u = U.col(l);
      const double uv = u.dot(m.v);
      Vec3 du = Vec3::Zero();
      for (int k = nS; k < 3; ++k)
        if (lambda(k) - lambda(l) > gap_floor)
          du += U.col(k) * (U.col(k).dot(dA * u) / (lambda(l) - lambda(k)));
      const double duv = u.dot(dv) + du.dot(m.v);
      const Vec3 dPu = dP * u;
      for (int q = 0; q < V; ++q) {
        const PointCluster& W = world[q];
        const Vec3 Pu = W.P * u;
        out.direct[q].block<3, 1>(0, r) += 2.0 * dPu.cross(u) - 2.0 / N * uv * dv.cross(u);
        out.direct[q].block<3, 1>(3, r) += 2.0 * dv.dot(u) * u;
        out.merged[q].block<3, 1>(0, r) += 2.0 * (W.P * du).cross(u) + 2.0 * Pu.cross(du) -
                                           2.0 / N * (duv * W.v.cross(u) + uv * W.v.cross(du));
        out.merged[q].block<3, 1>(3, r) += 2.0 * (W.v.dot(du) * u + W.v.dot(u) * du) -
                                           2.0 / N * W.N * (duv * u + uv * du);
      }
    }
  }
  // Back to perturbations in W (cost.h): g_r += [o]x g_t, a fixed linear map of every column.
  if (!origin.isZero()) {
    const Mat3 ox = hat(origin);
    for (int q = 0; q < V; ++q) {
      out.direct[q].topRows<3>() += ox * out.direct[q].bottomRows<3>();
      out.merged[q].topRows<3>() += ox * out.merged[q].bottomRows<3>();
    }
  }
  return out;
}

// One feature's L_c chained to the free blocks (eq. 54 chain, as RigProblem::linearize):
// L_c = (E_c + Phi) T_c over the feature's local blocks, E_c non-zero only in the rows of c's
// pose and extrinsic blocks. Everything includes the feature's robust weight.
struct ChainedFeature {
  std::vector<int> index;  ///< first global parameter index of each local block (sorted)
  Eigen::MatrixXd Phi;     ///< 6 * index.size() x 9
  struct Cluster {
    int obs = -1;             ///< observation index in the feature
    int lp = -1, le = -1;     ///< local row of the pose / extrinsic block, -1 when fixed
    Mat69 Ep = Mat69::Zero();  ///< E_c rows of the pose block
    Mat69 Ee = Mat69::Zero();  ///< E_c rows of the extrinsic block
    Mat9 T = Mat9::Identity(); ///< lidar frame -> W - origin
  };
  std::vector<Cluster> clusters;
};

bool chainFeature(const RigProblem& problem, const RigState& state, int i, ChainedFeature* out) {
  std::vector<int> obs_index;
  Vec3 origin;
  const auto world = problem.worldClusters(state, i, &obs_index, &origin);
  if (world.size() < 2) return false;
  const Feature& f = problem.features()[i];
  const double w = problem.weights()[i];
  const FeatureGradientJacobian d = featureGradientJacobian(f.kind, world, origin);

  out->index.clear();
  for (int o : obs_index) {
    const auto& c = f.observations[o];
    if (problem.poseIndex(c.keyframe) >= 0) out->index.push_back(problem.poseIndex(c.keyframe));
    if (problem.extrinsicIndex(c.lidar) >= 0) out->index.push_back(problem.extrinsicIndex(c.lidar));
  }
  std::sort(out->index.begin(), out->index.end());
  out->index.erase(std::unique(out->index.begin(), out->index.end()), out->index.end());
  if (out->index.empty()) return false;
  const auto local = [&](int global) {
    if (global < 0) return -1;
    return 6 * static_cast<int>(std::lower_bound(out->index.begin(), out->index.end(), global) -
                                out->index.begin());
  };
  out->Phi = Eigen::MatrixXd::Zero(6 * static_cast<Eigen::Index>(out->index.size()), 9);
  out->clusters.assign(obs_index.size(), {});
  for (std::size_t v = 0; v < obs_index.size(); ++v) {
    const auto& c = f.observations[obs_index[v]];
    ChainedFeature::Cluster& cl = out->clusters[v];
    cl.obs = obs_index[v];
    cl.lp = local(problem.poseIndex(c.keyframe));
    cl.le = local(problem.extrinsicIndex(c.lidar));
    SE3 G = state.T_W_B[c.keyframe] * state.T_B_L[c.lidar];
    G.translation() -= origin;  // the frame of worldClusters
    cl.T = coordinateTransform(G);
    // A pose perturbation is the [+] of G(j,k); an extrinsic one enters as M_j (rig.h).
    if (cl.lp >= 0) {
      cl.Ep = w * d.direct[v];
      out->Phi.middleRows<6>(cl.lp) += w * d.merged[v];
    }
    if (cl.le >= 0) {
      const Mat6 Mt = extrinsicChainJacobian(state.T_W_B[c.keyframe]).transpose();
      cl.Ee = w * Mt * d.direct[v];
      out->Phi.middleRows<6>(cl.le) += w * Mt * d.merged[v];
    }
  }
  return true;
}

Mat9 observationNoise(const RigProblem& problem, const ClusterObservation& c) {
  if (!c.noise.covariance.isZero(0.0)) return c.noise.covariance;
  return isotropicClusterNoise(c.cluster, problem.settings().noise_sigma_m[c.lidar]).covariance;
}

struct Partial {
  Eigen::MatrixXd B;
};

}  // namespace

ClusterNoise isotropicClusterNoise(const PointCluster& c, double sigma) {
  // sum_k B_k B_k^T with B_k of ClusterNoise::add: rows (a,b) are p_b e_a^T + p_a e_b^T and rows
  // 6..8 the identity, so the products are sums of p_a p_b (P), p_a (v) and 1 (N).
  ClusterNoise out;
  auto& S = out.covariance;
  for (int r = 0; r < 6; ++r) {
    const int a = kVechRow[r], b = kVechCol[r];
    for (int s = 0; s < 6; ++s) {
      const int cc = kVechRow[s], dd = kVechCol[s];
      S(r, s) = (a == cc ? c.P(b, dd) : 0.0) + (a == dd ? c.P(b, cc) : 0.0) +
                (b == cc ? c.P(a, dd) : 0.0) + (b == dd ? c.P(a, cc) : 0.0);
    }
    for (int i = 0; i < 3; ++i) {
      S(r, 6 + i) = (a == i ? c.v(b) : 0.0) + (b == i ? c.v(a) : 0.0);
      S(6 + i, r) = S(r, 6 + i);
    }
  }
  S.bottomRightCorner<3, 3>() = c.N * Mat3::Identity();
  S *= sigma * sigma;
  return out;
}

Eigen::MatrixXd gradientClusterJacobian(const RigProblem& problem, const RigState& state, int i,
                                        int observation) {
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(problem.numParameters(), 9);
  ChainedFeature cf;
  if (!chainFeature(problem, state, i, &cf)) return L;
  for (const auto& cl : cf.clusters) {
    if (cl.obs != observation) continue;
    Eigen::MatrixXd E = cf.Phi;  // L_c = (E_c + Phi) T_c (eq. 146-147)
    if (cl.lp >= 0) E.middleRows<6>(cl.lp) += cl.Ep;
    if (cl.le >= 0) E.middleRows<6>(cl.le) += cl.Ee;
    const Eigen::MatrixXd Lc = E * cl.T;
    for (std::size_t a = 0; a < cf.index.size(); ++a)
      L.middleRows<6>(cf.index[a]) = Lc.middleRows<6>(6 * static_cast<Eigen::Index>(a));
  }
  return L;
}

Eigen::MatrixXd sandwichMeat(const RigProblem& problem, const RigState& state) {
  const int n = problem.numParameters();
  const int nf = static_cast<int>(problem.features().size());
  const int num_parts = std::max(1, std::min(kReductionParts, nf / 8));
  std::vector<Partial> parts(num_parts);
  parallelRanges(nf, num_parts, problem.settings().num_threads, [&](int p, int b, int e) {
    Eigen::MatrixXd& B = parts[p].B;
    B = Eigen::MatrixXd::Zero(n, n);
    ChainedFeature cf;
    for (int i = b; i < e; ++i) {
      if (!chainFeature(problem, state, i, &cf)) continue;
      // B_i = sum_c (E_c + Phi) S_c (E_c + Phi)^T with S_c = T_c Sigma_c T_c^T (eq. 149-150),
      //     = sum_c E_c S_c E_c^T + Phi (sum_c S_c) Phi^T + X Phi^T + Phi X^T, X = sum_c E_c S_c:
      // O(V) small blocks plus one nl x nl product, never the nl x 9V stack of all L_c.
      const Eigen::Index nl = cf.Phi.rows();
      Eigen::MatrixXd Bl = Eigen::MatrixXd::Zero(nl, nl);
      Eigen::MatrixXd X = Eigen::MatrixXd::Zero(nl, 9);
      Mat9 S_sum = Mat9::Zero();
      const Feature& f = problem.features()[i];
      for (const auto& cl : cf.clusters) {
        const Mat9 S = cl.T * observationNoise(problem, f.observations[cl.obs]) * cl.T.transpose();
        S_sum += S;
        Mat69 Yp = Mat69::Zero(), Ye = Mat69::Zero();
        if (cl.lp >= 0) {
          Yp = cl.Ep * S;
          X.middleRows<6>(cl.lp) += Yp;
          Bl.block<6, 6>(cl.lp, cl.lp) += Yp * cl.Ep.transpose();
        }
        if (cl.le >= 0) {
          Ye = cl.Ee * S;
          X.middleRows<6>(cl.le) += Ye;
          Bl.block<6, 6>(cl.le, cl.le) += Ye * cl.Ee.transpose();
          if (cl.lp >= 0) {
            const Mat6 pe = Yp * cl.Ee.transpose();
            Bl.block<6, 6>(cl.lp, cl.le) += pe;
            Bl.block<6, 6>(cl.le, cl.lp) += pe.transpose();
          }
        }
      }
      const Eigen::MatrixXd PhiS = cf.Phi * S_sum;
      Bl.noalias() += PhiS * cf.Phi.transpose();
      Bl.noalias() += X * cf.Phi.transpose();
      Bl.noalias() += cf.Phi * X.transpose();
      for (std::size_t a = 0; a < cf.index.size(); ++a)
        for (std::size_t c = 0; c < cf.index.size(); ++c)
          B.block<6, 6>(cf.index[a], cf.index[c]) +=
              Bl.block<6, 6>(6 * static_cast<Eigen::Index>(a), 6 * static_cast<Eigen::Index>(c));
    }
  });
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(n, n);
  for (const auto& p : parts) B += p.B;  // fixed order: identical for every thread count
  return 0.5 * (B + B.transpose());
}

Eigen::MatrixXd sandwichFromHessian(const Eigen::MatrixXd& H, const Eigen::MatrixXd& B,
                                    const CovarianceSettings& settings) {
  // In the limit-scaled parameterisation x = d x_s: H_s = d H d, B_s = d B d, Sigma = d Sigma_s d.
  const Eigen::Index n = H.rows();
  if (n == 0) return H;
  const Eigen::VectorXd d = detail::limitScale(settings, n);
  const Eigen::MatrixXd Bs = d.asDiagonal() * B * d.asDiagonal();
  const detail::ScaledEigenBasis basis(d.asDiagonal() * (0.5 * (H + H.transpose())) * d.asDiagonal(), settings);
  const auto& es = basis.es;
  std::vector<Eigen::Index> obs, unobs;
  for (Eigen::Index i = 0; i < n; ++i) (basis.observed(i) ? obs : unobs).push_back(i);
  const Eigen::Index no = static_cast<Eigen::Index>(obs.size());
  Eigen::MatrixXd Vo(n, no);
  Eigen::VectorXd inv(no);
  for (Eigen::Index a = 0; a < no; ++a) {
    Vo.col(a) = es.eigenvectors().col(obs[a]);
    inv(a) = 1.0 / es.eigenvalues()(obs[a]);
  }
  // Observable part: H_s^+ B_s H_s^+ (eq. 52) in H's eigenbasis, its variances capped like
  // covarianceFromInformation; unobservable directions get kUnobservableVariance.
  const Eigen::MatrixXd K = inv.asDiagonal() * (Vo.transpose() * Bs * Vo) * inv.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ek(0.5 * (K + K.transpose()));
  const Eigen::VectorXd kv = ek.eigenvalues().cwiseMax(0.0).cwiseMin(kUnobservableVariance);
  const Eigen::MatrixXd W = Vo * ek.eigenvectors();
  Eigen::MatrixXd Ss = W * kv.asDiagonal() * W.transpose();
  for (Eigen::Index u : unobs) {
    const Eigen::VectorXd e = es.eigenvectors().col(u);
    Ss.noalias() += kUnobservableVariance * e * e.transpose();
  }
  return d.asDiagonal() * Ss * d.asDiagonal();
}

}  // namespace rigcal

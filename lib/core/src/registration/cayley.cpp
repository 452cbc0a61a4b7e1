#include "rigcal/core/registration/cayley.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <cmath>

namespace rigcal::registration {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

int pairCount(int n) { return n * (n - 1) / 2; }

/// Dense H of eq. 16 from the moment M = sum w x x^T: for pairs k = (i, j), l = (p, q),
/// (P^T P)_kl = [i=p] x_j x_q - [i=q] x_j x_p - [j=p] x_i x_q + [j=q] x_i x_p (from eq. 20).
MatrixXd normalMatrix(const MatrixXd& M) {
  const int n = static_cast<int>(M.rows());
  MatrixXd H(pairCount(n), pairCount(n));
  int k = 0;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j, ++k) {
      int l = 0;
      for (int p = 0; p < n; ++p) {
        for (int q = p + 1; q < n; ++q, ++l) {
          double h = 0.0;
          if (i == p) h += M(j, q);
          if (i == q) h -= M(j, p);
          if (j == p) h -= M(i, q);
          if (j == q) h += M(i, p);
          H(k, l) = h;
        }
      }
    }
  }
  return H;
}

MatrixXd pseudoInverse(const MatrixXd& H, double tol, int* dropped) {
  const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(H);
  const VectorXd& l = eig.eigenvalues();
  const double cut = tol * std::max(l.cwiseAbs().maxCoeff(), 1e-300);
  VectorXd inv = VectorXd::Zero(l.size());
  int drop = 0;
  for (Eigen::Index i = 0; i < l.size(); ++i) {
    if (l(i) > cut) inv(i) = 1.0 / l(i); else ++drop;
  }
  if (dropped) *dropped = drop;
  return eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
}

struct LinearSolve {
  MatrixXd G;
  int dropped = 0;
  bool ok = false;
};

LinearSolve solveLyapunov(const MatrixXd& M, const MatrixXd& K, double tol) {
  LinearSolve out;
  const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(M);
  if (eig.info() != Eigen::Success) return out;
  const MatrixXd& U = eig.eigenvectors();
  const VectorXd& l = eig.eigenvalues();
  const Eigen::Index n = M.rows();
  // Eigenvalues of H are l_j + l_k (j < k); the largest is l_max + l_second.
  const double cut = tol * std::max(l(n - 1) + l(n - 2), 1e-300);
  MatrixXd Kh = U.transpose() * K * U;
  for (Eigen::Index j = 0; j < n; ++j) {
    Kh(j, j) = 0.0;
    for (Eigen::Index k = j + 1; k < n; ++k) {
      const double mu = l(j) + l(k);
      const double v = mu > cut ? 0.5 * (Kh(j, k) - Kh(k, j)) / mu : 0.0;
      if (!(mu > cut)) ++out.dropped;
      Kh(j, k) = v;
      Kh(k, j) = -v;
    }
  }
  out.G = U * Kh * U.transpose();
  out.G = 0.5 * (out.G - out.G.transpose());
  out.ok = out.G.allFinite();
  return out;
}

LinearSolve solveDense(const MatrixXd& M, const MatrixXd& K, double tol) {
  LinearSolve out;
  const int n = static_cast<int>(M.rows());
  const MatrixXd H = normalMatrix(M);  // eq. 16
  const VectorXd v = vectorFromSkew(K);  // v_k = sum w (x_j d_i - x_i d_j) = K(i, j)
  const Eigen::LDLT<MatrixXd> ldlt(H);
  const VectorXd D = ldlt.vectorD();
  VectorXd g;
  if (ldlt.info() == Eigen::Success && D.minCoeff() > tol * std::max(D.maxCoeff(), 1e-300)) {
    g = ldlt.solve(v);  // eq. 15
  } else {
    g = pseudoInverse(H, tol, &out.dropped) * v;  // section D: g = H^+ v
  }
  out.G = skewFromVector(g, n);
  out.ok = out.G.allFinite();
  return out;
}

MatrixXd pointCov(const std::vector<MatrixXd>& covs, Eigen::Index i, Eigen::Index n) {
  if (covs.empty()) return MatrixXd::Zero(n, n);
  return covs.size() == 1 ? covs[0] : covs[static_cast<std::size_t>(i)];
}

}  // namespace

MatrixXd skewFromVector(const VectorXd& g, int n) {
  MatrixXd G = MatrixXd::Zero(n, n);
  int k = 0;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j, ++k) {
      G(i, j) = g(k);
      G(j, i) = -g(k);
    }
  }
  return G;
}

VectorXd vectorFromSkew(const MatrixXd& G) {
  const int n = static_cast<int>(G.rows());
  VectorXd g(pairCount(n));
  int k = 0;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) g(k++) = G(i, j);
  return g;
}

MatrixXd cayleyP(const VectorXd& x) {
  const int n = static_cast<int>(x.size());
  MatrixXd P = MatrixXd::Zero(n, pairCount(n));
  int k = 0;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j, ++k) {
      P(i, k) = x(j);   // (G x)_i gets  g_k x_j
      P(j, k) = -x(i);  // (G x)_j gets -g_k x_i
    }
  }
  return P;
}

MatrixXd cayleyRotation(const MatrixXd& G) {
  const MatrixXd I = MatrixXd::Identity(G.rows(), G.cols());
  return (I + G).partialPivLu().solve(I - G);  // eq. 4 / 17
}

CayleyResult cayleyRegistration(const MatrixXd& source, const MatrixXd& target,
                                const VectorXd& weights, const CayleySettings& settings,
                                const CayleyPointCovariance* cov) {
  CayleyResult out;
  const Eigen::Index n = source.rows();
  const Eigen::Index N = source.cols();
  if (n < 2 || target.rows() != n || target.cols() != N || N == 0) return out;
  if (!source.allFinite() || !target.allFinite()) return out;
  const VectorXd w = normalisedWeights(weights, N);
  if (w.size() == 0) return out;
  if (cov) {
    for (const auto* list : {&cov->target, &cov->source}) {
      if (!list->empty() && list->size() != 1 && list->size() != static_cast<std::size_t>(N)) return out;
      for (const MatrixXd& c : *list)
        if (c.rows() != n || c.cols() != n) return out;
    }
  }

  // eq. 5: centroids; eq. 6: centred points.
  VectorXd mb = VectorXd::Zero(n), mr = VectorXd::Zero(n);
  if (settings.estimate_translation) {
    mb = target * w;
    mr = source * w;
  }
  const MatrixXd bt = target.colwise() - mb;
  const MatrixXd rt0 = source.colwise() - mr;

  MatrixXd R = MatrixXd::Identity(n, n);
  MatrixXd R0 = R, G, Rs, x, d;
  for (int iter = 0; iter <= settings.max_refinements; ++iter) {
    R0 = R;
    const MatrixXd rt = R0 * rt0;
    x = bt + rt;  // eq. 11
    d = rt - bt;
    const MatrixXd M = x * w.asDiagonal() * x.transpose();
    const MatrixXd E = d * w.asDiagonal() * x.transpose();
    const MatrixXd K = E - E.transpose();
    const LinearSolve s = settings.solve == CayleySolve::kLyapunov
                              ? solveLyapunov(M, K, settings.singular_tolerance)
                              : solveDense(M, K, settings.singular_tolerance);
    if (!s.ok) {
      out.status = Status::kNumericalFailure;
      return out;
    }
    G = s.G;
    out.rank_deficiency = s.dropped;
    out.pseudo_inverse = s.dropped > 0;
    Rs = cayleyRotation(G);  // eq. 17
    R = Rs * R0;
    out.refinements = iter;
    if (vectorFromSkew(G).cwiseAbs().maxCoeff() < settings.refinement_tolerance) break;
  }
  out.R = R;
  out.t = mb - R * mr;
  out.g = vectorFromSkew(G);
  if (!out.R.allFinite() || !out.t.allFinite()) {
    out.status = Status::kNumericalFailure;
    return out;
  }
  out.status = out.pseudo_inverse ? Status::kDegenerate : Status::kOk;
  if (!cov) return out;

  // Covariance, first order in the point noise (eq. 26-41) at the last linear solve, whose
  // reference points are R0 r~. delta g = H^+ (delta v - delta H g) (eq. 30) with, per point,
  //   delta v_i - delta H_i g = w_i [A_i delta x_i + P^T(x_i) delta d_i],
  //   A_i = -P^T(d_i) + P^T(G x_i) - P^T(x_i) G   (eq. 27-31; P^T(a) c = -P^T(c) a),
  // delta x = delta b + R0 delta r, delta d = R0 delta r - delta b. Centring drops out exactly:
  // the centroid terms multiply sum w x~ = sum w d~ = 0.
  const int m = pairCount(static_cast<int>(n));
  const bool with_t = settings.estimate_translation;
  const Eigen::Index dim_y = m + (with_t ? 2 * n : 0);
  int dropped = 0;
  const MatrixXd Hp =
      pseudoInverse(normalMatrix(x * w.asDiagonal() * x.transpose()), settings.singular_tolerance, &dropped);
  MatrixXd S = MatrixXd::Zero(dim_y, dim_y);
  for (Eigen::Index i = 0; i < N; ++i) {
    const VectorXd xi = x.col(i), di = d.col(i);
    const MatrixXd Px = cayleyP(xi).transpose();  // P^T(x_i), m x n
    const MatrixXd A = -cayleyP(di).transpose() + cayleyP(G * xi).transpose() - Px * G;
    MatrixXd Jb = MatrixXd::Zero(dim_y, n), Jr = MatrixXd::Zero(dim_y, n);
    Jb.topRows(m) = w(i) * (A - Px);
    Jr.topRows(m) = w(i) * (A + Px) * R0;
    if (with_t) {
      Jb.middleRows(m, n) = w(i) * MatrixXd::Identity(n, n);
      Jr.bottomRows(n) = w(i) * MatrixXd::Identity(n, n);
    }
    const MatrixXd Sb = pointCov(cov->target, i, n), Sr = pointCov(cov->source, i, n);
    S.noalias() += Jb * Sb * Jb.transpose() + Jr * Sr * Jr.transpose();
  }
  out.cov_g = Hp * S.topLeftCorner(m, m) * Hp;  // eq. 32 / 37

  // eq. 38: delta R = -(I + G)^-1 delta G (R_s + I) R0; as a left increment of R = R_s R0,
  // W = delta R R^T = -(I + G)^-1 delta G (I + R_s^T). C maps delta g to w.
  const MatrixXd I = MatrixXd::Identity(n, n);
  const MatrixXd IpGinv = (I + G).partialPivLu().inverse();
  MatrixXd C(m, m);
  for (int k = 0; k < m; ++k) {
    const MatrixXd Wk = -IpGinv * skewFromVector(VectorXd::Unit(m, k), static_cast<int>(n)) *
                        (I + Rs.transpose());
    C.col(k) = vectorFromSkew(0.5 * (Wk - Wk.transpose()));
  }
  // eq. 39-40: Sigma_R = (I+G)^-1 [sum_k P(s_k) Sigma_g P^T(s_k)] (I+G)^-T, s_k = cols of R_s + I.
  MatrixXd inner = MatrixXd::Zero(n, n);
  const MatrixXd Sp = Rs + I;
  for (Eigen::Index k = 0; k < n; ++k) {
    const MatrixXd Pk = cayleyP(Sp.col(k));
    inner += Pk * out.cov_g * Pk.transpose();
  }
  out.cov_R_paper = IpGinv * inner * IpGinv.transpose();

  // Tangent [w; d_t]: t = b_bar - R r_bar, and with the left [+] t_true = Exp(W) t + d_t:
  // d_t = delta b_bar - R delta r_bar - W b_bar = delta b_bar - R delta r_bar - P(b_bar) w.
  const Eigen::Index dim = m + (with_t ? n : 0);
  MatrixXd L = MatrixXd::Zero(dim, dim_y);
  L.topLeftCorner(m, m) = C * Hp;
  if (with_t) {
    L.block(m, 0, n, m) = -cayleyP(mb) * C * Hp;
    L.block(m, m, n, n) = I;
    L.block(m, m + n, n, n) = -R;
  }
  out.cov_tangent = L * S * L.transpose();
  return out;
}

Vec3 so3FromCayleyOrder(const Eigen::Vector3d& w) {
  // eq. 12 for n = 3: W = [[0, w0, w1], [-w0, 0, w2], [-w1, -w2, 0]] = hat(phi).
  return Vec3(-w(2), w(1), -w(0));
}

Mat6 designCovariance3(const CayleyResult& result) {
  Mat6 out = Mat6::Zero();
  if (result.cov_tangent.rows() != 6) return out;
  Mat6 T = Mat6::Zero();
  T(0, 2) = -1.0;
  T(1, 1) = 1.0;
  T(2, 0) = -1.0;
  T.bottomRightCorner<3, 3>().setIdentity();
  return T * result.cov_tangent * T.transpose();
}

}  // namespace rigcal::registration

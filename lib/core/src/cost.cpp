#include "rigcal/core/cost.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>

namespace rigcal {

namespace {

// Eigen-decomposition of A(C), eigenvalues ascending: index 0 is lambda_3 (BALM2 numbering is
// descending; S of the cost is {0} for a plane and {0, 1} for an edge here).
struct Eig {
  Vec3 lambda;
  Mat3 u;  // columns are eigenvectors
};

Eig decompose(const PointCluster& c) {
  Eigen::SelfAdjointEigenSolver<Mat3> es(c.scatter());
  return {es.eigenvalues(), es.eigenvectors()};
}

int numCostEigenvalues(FeatureKind kind) { return kind == FeatureKind::kPlane ? 1 : 2; }

}  // namespace

double featureCost(FeatureKind kind, const PointCluster& merged) {
  if (merged.empty()) return 0.0;
  const Vec3 lambda = Eigen::SelfAdjointEigenSolver<Mat3>(merged.scatter(), Eigen::EigenvaluesOnly)
                          .eigenvalues();
  double sum = 0.0;
  for (int l = 0; l < numCostEigenvalues(kind); ++l) sum += lambda(l);
  return merged.N * sum;
}

Eigen::MatrixXd FeatureDerivatives::denseHessian() const {
  const Eigen::Index n = J.size();
  Eigen::MatrixXd H = U * s.asDiagonal() * U.transpose();
  for (std::size_t v = 0; v < D.size(); ++v) H.block<6, 6>(6 * v, 6 * v) += D[v];
  return H.topLeftCorner(n, n);
}

namespace {

// Maps derivatives in the shifted frame W' = W - o back to perturbations in W (see cost.h).
void unshift(const Vec3& o, FeatureDerivatives* d, bool with_hessian) {
  const Eigen::Index V = d->J.size() / 6;
  const Mat3 ox = hat(o);
  for (Eigen::Index v = 0; v < V; ++v) {
    const Vec3 g_t = d->J.segment<3>(6 * v + 3);
    d->J.segment<3>(6 * v) += ox * g_t;  // L^T J'
    if (!with_hessian) continue;
    auto Uv = d->U.middleRows(6 * v, 6);
    Uv.topRows<3>() += ox * Uv.bottomRows<3>();
    Mat6& D = d->D[v];
    // L^T D L with L^T = [[I, [o]x], [0, I]], L = [[I, 0], [-[o]x, I]].
    D.topRows<3>() += ox * D.bottomRows<3>();
    D.leftCols<3>() -= D.rightCols<3>() * ox;
    // d^2/dphi^2 of g_t^T (1/2)[phi]x^2 o.
    D.topLeftCorner<3, 3>() += 0.5 * (o * g_t.transpose() + g_t * o.transpose()) - g_t.dot(o) * Mat3::Identity();
  }
}

}  // namespace

FeatureDerivatives featureDerivatives(FeatureKind kind, const std::vector<PointCluster>& world,
                                      bool with_hessian, const Vec3& origin) {
  // Derivation (equivalent to Theorem 4, written out per pose): a left perturbation (phi, dt) of
  // pose v moves its world points p -> Exp(phi) p + dt, so
  //   dP_v/dphi_a = [e_a]x P_v - P_v [e_a]x,  dP_v/dt_a = e_a v_v^T + v_v e_a^T,
  //   dv_v/dphi = -[v_v]x,                   dv_v/dt = N_v I,
  // with A = P/N - v v^T / N^2 of the merged cluster. First-order eigenvalue perturbation
  // d lambda_l = u_l^T dA u_l gives J (eq. 30); the second order adds u_l^T (d^2 A) u_l and the
  // eigen-gap terms 2 (u_k^T dA u_l)^2 / (lambda_l - lambda_k) (eq. 31).
  const int V = static_cast<int>(world.size());
  FeatureDerivatives out;
  out.J = Eigen::VectorXd::Zero(6 * V);
  const PointCluster merged = mergedCluster(world);
  if (merged.empty()) return out;
  const double N = merged.N;
  const Eig eig = decompose(merged);
  const int nS = numCostEigenvalues(kind);
  for (int l = 0; l < nS; ++l) out.cost += N * eig.lambda(l);

  // Low-rank columns: for each l in S one g (weight -2/N) and, for each k not in S, one a_kl
  // (weight 2N / (lambda_l - lambda_k)), unless the gap is numerically zero.
  const double gap_floor = kRepeatedEigenvalueGap * std::max(std::abs(eig.lambda(2)), 1e-300);
  std::vector<std::array<int, 2>> gap_pairs;  // (l, k)
  if (with_hessian) {
    for (int l = 0; l < nS; ++l)
      for (int k = nS; k < 3; ++k)
        if (eig.lambda(k) - eig.lambda(l) > gap_floor) gap_pairs.push_back({l, k});
    const int r = nS + static_cast<int>(gap_pairs.size());
    out.U = Eigen::MatrixXd::Zero(6 * V, r);
    out.s = Eigen::VectorXd::Zero(r);
    out.D.assign(V, Mat6::Zero());
  }

  for (int l = 0; l < nS; ++l) {
    const Vec3 u = eig.u.col(l);
    const double uv = u.dot(merged.v);
    if (with_hessian) out.s(l) = -2.0 / N;
    const Mat3 ux = hat(u);
    for (int q = 0; q < V; ++q) {
      const PointCluster& W = world[q];
      const Vec3 w = W.P * u;
      const Vec3 vxu = W.v.cross(u);
      // J = N * u^T (dA) u
      out.J.segment<3>(6 * q) += 2.0 * w.cross(u) - 2.0 / N * uv * vxu;
      out.J.segment<3>(6 * q + 3) += 2.0 * W.v.dot(u) * u - 2.0 / N * uv * W.N * u;
      if (!with_hessian) continue;
      // g_q = d(u . v)/d(pose q), the common column of the v v^T term.
      out.U.block<3, 1>(6 * q, l) = vxu;
      out.U.block<3, 1>(6 * q + 3, l) = W.N * u;
      // Diagonal block: N * u^T (d^2 P_q / N) u - (2/N)(u.v) u^T d^2 v_q.
      Mat6& Dq = out.D[q];
      const Mat3 rr = w * u.transpose() + u * w.transpose() - 2.0 * u.dot(w) * Mat3::Identity() +
                      2.0 * ux * W.P * ux.transpose();
      const Mat3 Q = 0.5 * (W.v * u.transpose() + u * W.v.transpose()) - u.dot(W.v) * Mat3::Identity();
      Dq.topLeftCorner<3, 3>() += rr - 2.0 / N * uv * Q;
      Dq.topRightCorner<3, 3>() += 2.0 * vxu * u.transpose();
      Dq.bottomLeftCorner<3, 3>() += 2.0 * u * vxu.transpose();
      Dq.bottomRightCorner<3, 3>() += 2.0 * W.N * u * u.transpose();
    }
  }

  if (!with_hessian) {
    if (!origin.isZero()) unshift(origin, &out, false);
    return out;
  }
  for (std::size_t c = 0; c < gap_pairs.size(); ++c) {
    const int l = gap_pairs[c][0], k = gap_pairs[c][1];
    const Vec3 ul = eig.u.col(l), uk = eig.u.col(k);
    const double vul = merged.v.dot(ul), vuk = merged.v.dot(uk);
    const int col = nS + static_cast<int>(c);
    out.s(col) = 2.0 * N / (eig.lambda(l) - eig.lambda(k));
    for (int q = 0; q < V; ++q) {
      const PointCluster& W = world[q];
      // a_q = d(u_k^T A u_l)/d(pose q)
      out.U.block<3, 1>(6 * q, col) =
          ((W.P * ul).cross(uk) + (W.P * uk).cross(ul)) / N -
          (vul * W.v.cross(uk) + vuk * W.v.cross(ul)) / (N * N);
      out.U.block<3, 1>(6 * q + 3, col) =
          (W.v.dot(ul) * uk + W.v.dot(uk) * ul) / N - (vul * W.N * uk + vuk * W.N * ul) / (N * N);
    }
  }
  if (!origin.isZero()) unshift(origin, &out, true);
  return out;
}

}  // namespace rigcal

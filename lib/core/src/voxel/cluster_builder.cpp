#include "rigcal/core/voxel/cluster_builder.h"

namespace rigcal {

void NoiseAccumulator::add(const Vec3& p_L) {
  const double r2 = p_L.squaredNorm();
  if (r2 <= 0.0) {  // Sigma_p = s_r^2 I at the origin (PointNoiseModel::covariance)
    Sb0_ += sr2_;
    return;
  }
  const double a = sr2_ / r2 - sa2_;
  const double b = sa2_ * r2;
  // w = B p: rows (i, j) of vech give e_i p_j + p_i e_j applied to p = 2 p_i p_j; rows 6..8 give p.
  Eigen::Matrix<double, 9, 1> w;
  for (int r = 0; r < 6; ++r) w(r) = 2.0 * p_L(kVechRow[r]) * p_L(kVechCol[r]);
  w.tail<3>() = p_L;
  Sa_.selfadjointView<Eigen::Upper>().rankUpdate(w, a);
  if (b != 0.0) {
    Sb2_.noalias() += b * p_L * p_L.transpose();
    Sb1_ += b * p_L;
    Sb0_ += b;
  }
}

ClusterNoise NoiseAccumulator::finish() const {
  ClusterNoise out;
  ClusterNoise::Mat9& C = out.covariance;
  C = Sa_.selfadjointView<Eigen::Upper>();
  // sum b B B^T. Row r = (i, j) of B is p_j e_i + p_i e_j, so for rows r = (i, j), s = (k, l):
  //   B_r . B_s = p_j p_l [i=k] + p_j p_k [i=l] + p_i p_l [j=k] + p_i p_k [j=l],
  //   B_r . e_m (rows 6..8) = p_j [i=m] + p_i [j=m],   e_m . e_n = [m=n].
  for (int r = 0; r < 6; ++r) {
    const int i = kVechRow[r], j = kVechCol[r];
    for (int s = 0; s < 6; ++s) {
      const int k = kVechRow[s], l = kVechCol[s];
      double v = 0.0;
      if (i == k) v += Sb2_(j, l);
      if (i == l) v += Sb2_(j, k);
      if (j == k) v += Sb2_(i, l);
      if (j == l) v += Sb2_(i, k);
      C(r, s) += v;
    }
    for (int m = 0; m < 3; ++m) {
      double v = 0.0;
      if (i == m) v += Sb1_(j);
      if (j == m) v += Sb1_(i);
      C(r, 6 + m) += v;
      C(6 + m, r) += v;
    }
  }
  C.bottomRightCorner<3, 3>().diagonal().array() += Sb0_;
  return out;
}

PointCluster ClusterBuilder::finish() const {
  SE3 shift = SE3::Identity();
  shift.translation() = ref_;
  return cluster_.transformed(shift);  // Theorem 1 with T = (I, ref)
}

}  // namespace rigcal

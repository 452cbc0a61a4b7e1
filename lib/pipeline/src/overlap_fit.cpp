#include "rigcal/pipeline/overlap_fit.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

#include "rigcal/pipeline/icp.h"

namespace rigcal {

namespace {

Eigen::Matrix3Xf transformed(const SE3& T, const Eigen::Matrix3Xf& p) { return T.cast<float>() * p; }

Eigen::Matrix3Xf concat(const Eigen::Matrix3Xf& a, const Eigen::Matrix3Xf& b) {
  Eigen::Matrix3Xf m(3, a.cols() + b.cols());
  m << a, b;
  return m;
}

}  // namespace

Eigen::Matrix3Xd planarNormals(const Eigen::Matrix3Xf& points, const NearestNeighbors& tree, int k) {
  Eigen::Matrix3Xd normals = Eigen::Matrix3Xd::Zero(3, points.cols());
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    const auto nb = tree.knn(points.col(i).cast<double>(), k);
    if (nb.size() < static_cast<std::size_t>(kMinNormalNeighbors)) continue;
    Vec3 c = Vec3::Zero();
    for (const auto& n : nb) c += points.col(n.index).cast<double>();
    c /= static_cast<double>(nb.size());
    Mat3 S = Mat3::Zero();
    for (const auto& n : nb) {
      const Vec3 d = points.col(n.index).cast<double>() - c;
      S += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Mat3> es(S);
    if (es.eigenvalues()(0) < kPlanarSpreadRatio * es.eigenvalues()(1)) normals.col(i) = es.eigenvectors().col(0);
  }
  return normals;
}

BaseMap buildBaseMap(const KeyframedCapture& cap, double voxel_m, int normal_neighbors) {
  BaseMap m;
  const KeyframedLidar& base = cap.lidars[0];
  Eigen::Matrix3Xf all(3, 0);
  for (std::size_t i = 0; i < base.scans.size(); ++i)
    all = voxelDownsample(concat(all, transformed(cap.T_W_B[base.keyframe[i]], base.scans[i].points)), voxel_m);
  m.points = all;
  m.tree = std::make_unique<NearestNeighbors>(m.points);
  m.normals = planarNormals(m.points, *m.tree, normal_neighbors);
  return m;
}

OverlapResult overlapFit(const std::vector<Eigen::Matrix3Xd>& sources, const std::vector<SE3>& poses,
                         const BaseMap& map, const SE3& X0, int iterations, double gate_m, double min_gate_m,
                         double huber_m, double score_distance_m) {
  OverlapResult out;
  out.X = X0;
  double gate = gate_m;
  for (int it = 0; it <= iterations; ++it) {
    Mat6 H = Mat6::Zero();
    Vec6 g = Vec6::Zero();
    double sum_sq = 0.0;
    int n_in = 0, n_close = 0, n_all = 0;
    for (std::size_t j = 0; j < sources.size(); ++j) {
      const SE3 G = poses[j] * out.X;
      const Mat3 Rj = poses[j].linear();
      for (Eigen::Index c = 0; c < sources[j].cols(); ++c) {
        ++n_all;
        const Vec3 y = out.X * sources[j].col(c).eval();
        const Vec3 w = G * sources[j].col(c).eval();
        const Neighbor nb = map.tree->nearest(w, std::max(gate, score_distance_m));
        if (nb.index < 0) continue;
        const double dist = std::sqrt(nb.squared_distance);
        if (dist < score_distance_m) ++n_close;
        if (dist > gate) continue;
        const Vec3 n = map.normals.col(nb.index);
        if (n.squaredNorm() < kMinNormalSquaredNorm) continue;
        const double r = n.dot(w - map.points.col(nb.index).cast<double>());
        const double wgt = std::abs(r) <= huber_m ? 1.0 : huber_m / std::abs(r);
        Eigen::Matrix<double, 1, 6> J;
        J.head<3>() = -(n.transpose() * Rj * hat(y));
        J.tail<3>() = n.transpose() * Rj;
        H += wgt * J.transpose() * J;
        g += wgt * J.transpose() * r;
        sum_sq += r * r;
        ++n_in;
      }
    }
    out.inliers = n_in;
    out.share = n_all > 0 ? static_cast<double>(n_close) / n_all : 0.0;
    out.rmse_m = n_in > 0 ? std::sqrt(sum_sq / n_in) : 0.0;
    if (it == iterations || n_in < kOverlapMinInliers) break;
    const Eigen::LDLT<Mat6> ldlt(H + kOverlapDamping * Mat6::Identity() * std::max(1.0, H.trace()));
    const Vec6 d = -ldlt.solve(g);
    if (!d.allFinite()) break;
    out.X = boxplus(out.X, d);
    gate = std::max(min_gate_m, std::min(gate, kOverlapGateRmseFactor * out.rmse_m + min_gate_m));
    if (d.head<3>().norm() < kOverlapMinStep && d.tail<3>().norm() < kOverlapMinStep) break;
  }
  out.ok = out.inliers >= kOverlapMinInliers && out.X.matrix().allFinite();
  return out;
}

std::vector<Eigen::Matrix3Xd> downsampledScans(const KeyframedLidar& l, const std::vector<std::size_t>& which,
                                               double voxel_m, Eigen::Index max_points) {
  std::vector<Eigen::Matrix3Xd> out;
  for (const std::size_t i : which) {
    const Eigen::Matrix3Xf d = voxelDownsample(l.scans[i].points, voxel_m);
    const Eigen::Index stride = std::max<Eigen::Index>(1, (d.cols() + max_points - 1) / std::max<Eigen::Index>(1, max_points));
    Eigen::Matrix3Xd p(3, (d.cols() + stride - 1) / stride);
    for (Eigen::Index c = 0; c < p.cols(); ++c) p.col(c) = d.col(c * stride).cast<double>();
    out.push_back(p);
  }
  return out;
}

std::vector<std::size_t> spreadIndices(std::size_t n, int count) {
  std::vector<std::size_t> out;
  if (n == 0) return out;
  const std::size_t m = std::min<std::size_t>(n, static_cast<std::size_t>(std::max(1, count)));
  for (std::size_t i = 0; i < m; ++i) out.push_back(m == 1 ? 0 : i * (n - 1) / (m - 1));
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

PlacedScans placedScans(const KeyframedCapture& cap, int k, int keyframes, double fine_voxel_m, Eigen::Index fine_points) {
  const KeyframedLidar& l = cap.lidars[k];
  const std::vector<std::size_t> which = spreadIndices(l.scans.size(), keyframes);
  PlacedScans out;
  for (const auto i : which) out.poses.push_back(cap.T_W_B[l.keyframe[i]]);
  out.coarse = downsampledScans(l, which, kCoarseScanVoxelM, kCoarseScanPoints);
  out.fine = downsampledScans(l, which, fine_voxel_m, fine_points);
  return out;
}

}  // namespace rigcal

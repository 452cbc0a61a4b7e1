#include "rigcal/pipeline/overlap_fit.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <utility>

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

Vec3 planarNormal(const Eigen::Matrix3Xf& points, const NearestNeighbors& tree, int k, Eigen::Index i) {
  const auto nb = tree.knn(points.col(i).cast<double>(), k);
  if (nb.size() < static_cast<std::size_t>(kMinNormalNeighbors)) return Vec3::Zero();
  Vec3 c = Vec3::Zero();
  for (const auto& n : nb) c += points.col(n.index).cast<double>();
  c /= static_cast<double>(nb.size());
  Mat3 S = Mat3::Zero();
  for (const auto& n : nb) {
    const Vec3 d = points.col(n.index).cast<double>() - c;
    S += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Mat3> es(S);
  return es.eigenvalues()(0) < kPlanarSpreadRatio * es.eigenvalues()(1) ? Vec3(es.eigenvectors().col(0)) : Vec3::Zero();
}

Eigen::Matrix3Xd planarNormals(const Eigen::Matrix3Xf& points, const NearestNeighbors& tree, int k) {
  Eigen::Matrix3Xd normals(3, points.cols());
  for (Eigen::Index i = 0; i < points.cols(); ++i) normals.col(i) = planarNormal(points, tree, k, i);
  return normals;
}

BaseMap buildBaseMap(const KeyframedCapture& cap, double voxel_m, int normal_neighbors) {
  const auto mapOf = [&](Eigen::Matrix3Xf points) {
    BaseMap m;
    m.points = std::move(points);
    m.tree = std::make_unique<NearestNeighbors>(m.points);
    m.normals = planarNormals(m.points, *m.tree, normal_neighbors);
    return m;
  };
  const KeyframedLidar& base = cap.lidars[0];
  Eigen::Matrix3Xf all(3, 0);
  for (std::size_t i = 0; i < base.scans.size(); ++i)
    all = voxelDownsample(concat(all, transformed(cap.T_W_B[base.keyframe[i]], base.scans[i].points)), voxel_m);
  BaseMap m = mapOf(std::move(all));
  m.coarse = std::make_unique<BaseMap>(mapOf(voxelDownsample(m.points, std::max(voxel_m, kCoarseScanVoxelM))));
  return m;
}

OverlapFit::OverlapFit(const std::vector<Eigen::Matrix3Xd>& sources, const std::vector<SE3>& poses,
                       const BaseMap& map, const SE3& X0, double gate_m, double min_gate_m, double huber_m,
                       double score_distance_m)
    : sources_(&sources), poses_(&poses), map_(&map), gate_(gate_m), min_gate_(min_gate_m), huber_(huber_m),
      score_distance_(score_distance_m) {
  out_.X = X0;
  evaluate();
}

void OverlapFit::evaluate() {
  H_.setZero();
  g_.setZero();
  double sum_sq = 0.0;
  int n_in = 0, n_close = 0, n_all = 0;
  for (std::size_t j = 0; j < sources_->size(); ++j) {
    const Eigen::Matrix3Xd& source = (*sources_)[j];
    const SE3 G = (*poses_)[j] * out_.X;
    const Mat3 Rj = (*poses_)[j].linear();
    for (Eigen::Index c = 0; c < source.cols(); ++c) {
      ++n_all;
      const Vec3 y = out_.X * source.col(c).eval();
      const Vec3 w = G * source.col(c).eval();
      const Neighbor nb = map_->tree->nearest(w, std::max(gate_, score_distance_));
      if (nb.index < 0) continue;
      const double dist = std::sqrt(nb.squared_distance);
      if (dist < score_distance_) ++n_close;
      if (dist > gate_) continue;
      const Vec3 n = map_->normals.col(nb.index);
      if (n.squaredNorm() < kMinNormalSquaredNorm) continue;
      const double r = n.dot(w - map_->points.col(nb.index).cast<double>());
      const double wgt = std::abs(r) <= huber_ ? 1.0 : huber_ / std::abs(r);
      Eigen::Matrix<double, 1, 6> J;
      J.head<3>() = -(n.transpose() * Rj * hat(y));
      J.tail<3>() = n.transpose() * Rj;
      H_ += wgt * J.transpose() * J;
      g_ += wgt * J.transpose() * r;
      sum_sq += r * r;
      ++n_in;
    }
  }
  out_.inliers = n_in;
  out_.share = n_all > 0 ? static_cast<double>(n_close) / n_all : 0.0;
  out_.rmse_m = n_in > 0 ? std::sqrt(sum_sq / n_in) : 0.0;
  done_ = done_ || n_in < kOverlapMinInliers;
}

void OverlapFit::run(int steps) {
  for (int i = 0; i < steps && !done_; ++i) {
    const Eigen::LDLT<Mat6> ldlt(H_ + kOverlapDamping * Mat6::Identity() * std::max(1.0, H_.trace()));
    const Vec6 d = -ldlt.solve(g_);
    if (!d.allFinite()) {
      done_ = true;
      break;
    }
    out_.X = boxplus(out_.X, d);
    gate_ = std::max(min_gate_, std::min(gate_, kOverlapGateRmseFactor * out_.rmse_m + min_gate_));
    // A step this small ends the fit without scoring the new X (within kOverlapMinStep of the old).
    if (d.head<3>().norm() < kOverlapMinStep && d.tail<3>().norm() < kOverlapMinStep) {
      done_ = true;
      break;
    }
    evaluate();
  }
}

OverlapResult OverlapFit::result() const {
  OverlapResult r = out_;
  r.ok = r.inliers >= kOverlapMinInliers && r.X.matrix().allFinite();
  return r;
}

OverlapResult overlapFit(const std::vector<Eigen::Matrix3Xd>& sources, const std::vector<SE3>& poses,
                         const BaseMap& map, const SE3& X0, int iterations, double gate_m, double min_gate_m,
                         double huber_m, double score_distance_m) {
  OverlapFit fit(sources, poses, map, X0, gate_m, min_gate_m, huber_m, score_distance_m);
  fit.run(iterations);
  return fit.result();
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

#include "rigcal/pipeline/icp.h"

#include "rigcal/core/registration/fs3r.h"
#include "rigcal/search/nearest_neighbors.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <tuple>
#include <vector>

namespace rigcal {

const char* toString(IcpStatus status) {
  switch (status) {
    case IcpStatus::kConverged: return "converged";
    case IcpStatus::kMaxIterations: return "max_iterations";
    case IcpStatus::kTooFewCorrespondences: return "too_few_correspondences";
    case IcpStatus::kSolverFailure: return "solver_failure";
    case IcpStatus::kInvalidInput: return "invalid_input";
  }
  return "unknown";
}

struct IcpTarget::Impl {
  Eigen::Matrix3Xd points;
  Eigen::Matrix3Xd normals;  ///< empty without normals; zero column = no valid normal
  NearestNeighbors tree;
  explicit Impl(const Eigen::Matrix3Xf& p) : points(p.cast<double>()), tree(p) {}
};

IcpTarget::IcpTarget(const Eigen::Matrix3Xf& points, bool with_normals, int normal_neighbors)
    : impl_(std::make_unique<Impl>(points)) {
  if (!with_normals) return;
  Impl& m = *impl_;
  m.normals = Eigen::Matrix3Xd::Zero(3, m.points.cols());
  for (Eigen::Index i = 0; i < m.points.cols(); ++i) {
    const std::vector<Neighbor> nb = m.tree.knn(m.points.col(i), normal_neighbors);
    if (nb.size() < 3) continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const Neighbor& n : nb) mean += m.points.col(n.index);
    mean /= static_cast<double>(nb.size());
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (const Neighbor& n : nb) {
      const Eigen::Vector3d d = m.points.col(n.index) - mean;
      C += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C);
    m.normals.col(i) = eig.eigenvectors().col(0);  // smallest eigenvalue: the plane normal
  }
}
IcpTarget::~IcpTarget() = default;
IcpTarget::IcpTarget(IcpTarget&&) noexcept = default;
IcpTarget& IcpTarget::operator=(IcpTarget&&) noexcept = default;
std::size_t IcpTarget::size() const { return impl_->tree.size(); }
bool IcpTarget::hasNormals() const { return impl_->normals.cols() > 0; }

Eigen::Matrix3Xf voxelDownsample(const Eigen::Matrix3Xf& points, double voxel_m) {
  if (!(voxel_m > 0.0)) return points;
  std::vector<std::array<long, 3>> cell;  // of each finite point
  std::vector<Eigen::Index> column;
  cell.reserve(static_cast<std::size_t>(points.cols()));
  column.reserve(static_cast<std::size_t>(points.cols()));
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    if (!points.col(i).allFinite()) continue;
    const Eigen::Vector3d p = points.col(i).cast<double>();
    cell.push_back({static_cast<long>(std::floor(p.x() / voxel_m)), static_cast<long>(std::floor(p.y() / voxel_m)),
                    static_cast<long>(std::floor(p.z() / voxel_m))});
    column.push_back(i);
  }
  // The finite points in (cell, column) order: each cell's points are summed in input order and
  // the cells come out in key order. One sort of 64-bit words (the cell's offsets from the lowest
  // cell and the point's rank, packed in that order) where they fit, else of the ranks.
  const std::size_t n = cell.size();
  std::vector<std::size_t> order(n);
  std::array<long, 3> lo{}, hi{};
  for (int r = 0; r < 3; ++r) lo[r] = hi[r] = n > 0 ? cell[0][r] : 0;
  for (const auto& c : cell)
    for (int r = 0; r < 3; ++r) lo[r] = std::min(lo[r], c[r]), hi[r] = std::max(hi[r], c[r]);
  const auto bits = [](unsigned long v) { return v == 0 ? 0 : 64 - __builtin_clzl(v); };
  const int rank_bits = bits(n);
  std::array<int, 3> axis_bits{};
  int total = rank_bits;
  // Offsets in unsigned arithmetic: hi - lo always fits there.
  const auto offset = [&](long v, int r) { return static_cast<unsigned long>(v) - static_cast<unsigned long>(lo[r]); };
  for (int r = 0; r < 3; ++r) total += axis_bits[r] = bits(offset(hi[r], r));
  if (total <= 64) {
    std::vector<std::uint64_t> word(n);
    for (std::size_t i = 0; i < n; ++i) {
      std::uint64_t w = 0;
      for (int r = 0; r < 3; ++r) w = (w << axis_bits[r]) | offset(cell[i][r], r);
      word[i] = rank_bits == 0 ? w : (w << rank_bits) | i;
    }
    std::sort(word.begin(), word.end());
    const std::uint64_t rank_mask = rank_bits == 0 ? 0 : ~std::uint64_t{0} >> (64 - rank_bits);
    for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::size_t>(word[i] & rank_mask);
  } else {
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return std::tie(cell[a], a) < std::tie(cell[b], b); });
  }
  Eigen::Index cells = 0;
  for (std::size_t i = 0; i < n; ++i) cells += i == 0 || cell[order[i]] != cell[order[i - 1]];
  Eigen::Matrix3Xf out(3, cells);
  Eigen::Index k = 0;
  for (std::size_t i = 0; i < n;) {
    const std::array<long, 3>& c = cell[order[i]];
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int count = 0;
    for (; i < n && cell[order[i]] == c; ++i, ++count) sum += points.col(column[order[i]]).cast<double>();
    out.col(k++) = (sum / count).cast<float>();
  }
  return out;
}

namespace {

struct Correspondence {
  Eigen::Index source;
  int target;
  double residual;  ///< |q - Tp| (point-to-point) or |n^T (Tp - q)| (point-to-plane) [m]
  double weight;
};

/// Robust weights on the gated correspondences (Huber or trimming); returns the kept ones.
void applyKernel(std::vector<Correspondence>& c, const IcpSettings& s) {
  if (s.kernel == IcpRobustKernel::kHuber) {
    for (Correspondence& x : c)
      x.weight = x.residual <= s.huber_delta_m ? 1.0 : s.huber_delta_m / x.residual;
  } else if (s.kernel == IcpRobustKernel::kTrimmed && !c.empty()) {
    const std::size_t keep = std::max<std::size_t>(
        1, static_cast<std::size_t>(std::ceil(s.trimmed_fraction * static_cast<double>(c.size()))));
    std::nth_element(c.begin(), c.begin() + static_cast<std::ptrdiff_t>(keep - 1), c.end(),
                     [](const Correspondence& a, const Correspondence& b) { return a.residual < b.residual; });
    c.resize(keep);
  }
}

}  // namespace

IcpResult icp(const Eigen::Matrix3Xf& source_in, const IcpTarget& target, const SE3& T_init,
              const IcpSettings& s) {
  IcpResult out;
  out.T_target_source = T_init;
  const bool plane = s.method == IcpMethod::kPointToPlane;
  if (source_in.cols() == 0 || target.size() == 0 || !T_init.matrix().allFinite() ||
      !(s.max_correspondence_distance_m > 0.0) || (plane && !target.hasNormals())) {
    out.message = plane && !target.hasNormals() ? "point-to-plane needs a target built with normals"
                                                : "empty source/target, bad initial pose or gate";
    return out;
  }
  const Eigen::Matrix3Xd source = voxelDownsample(source_in, s.source_voxel_m).cast<double>();
  const IcpTarget::Impl& tg = target.impl();
  SE3 T = T_init;
  double gate = s.max_correspondence_distance_m;
  std::vector<Correspondence> corr;
  corr.reserve(static_cast<std::size_t>(source.cols()));
  for (int iter = 1; iter <= s.max_iterations; ++iter) {
    out.iterations = iter;
    // Correspondences: nearest target point within the gate.
    corr.clear();
    for (Eigen::Index i = 0; i < source.cols(); ++i) {
      const Eigen::Vector3d p = T * source.col(i);
      const Neighbor nb = tg.tree.nearest(p, gate);
      if (nb.index < 0) continue;
      double r = std::sqrt(nb.squared_distance);
      if (plane) {
        const Eigen::Vector3d n = tg.normals.col(nb.index);
        if (n.squaredNorm() < 0.5) continue;
        r = std::abs(n.dot(p - tg.points.col(nb.index)));
      }
      corr.push_back({i, nb.index, r, 1.0});
    }
    applyKernel(corr, s);
    out.inliers = corr.size();
    if (corr.size() < s.min_correspondences) {
      out.status = IcpStatus::kTooFewCorrespondences;
      out.message = "only " + std::to_string(corr.size()) + " correspondences within " + std::to_string(gate) + " m";
      out.T_target_source = T;
      return out;
    }
    double sum_w = 0.0, sum_wr2 = 0.0;
    for (const Correspondence& c : corr) {
      sum_w += c.weight;
      sum_wr2 += c.weight * c.residual * c.residual;
    }
    out.rmse_m = std::sqrt(sum_wr2 / sum_w);

    SE3 T_new;
    if (!plane) {
      // Weighted point-to-point registration of the original source points: FS3R (Algorithm 1).
      Eigen::Matrix3Xd P(3, static_cast<Eigen::Index>(corr.size())), Q(3, P.cols());
      Eigen::VectorXd w(P.cols());
      for (std::size_t k = 0; k < corr.size(); ++k) {
        P.col(static_cast<Eigen::Index>(k)) = source.col(corr[k].source);
        Q.col(static_cast<Eigen::Index>(k)) = tg.points.col(corr[k].target);
        w(static_cast<Eigen::Index>(k)) = corr[k].weight;
      }
      const registration::Rigid3 r = registration::fs3r(P, Q, w);
      if (r.status != registration::Status::kOk) {
        out.status = IcpStatus::kSolverFailure;
        out.message = std::string("FS3R: ") + registration::toString(r.status);
        out.T_target_source = T;
        return out;
      }
      T_new = r.T_target_source();
    } else {
      // Gauss-Newton on d = [w; v] with T <- T [+] d: r = n^T (Exp(w) p' + v - q),
      // dr/dd = [(p' x n)^T, n^T] at d = 0.
      Mat6 A = Mat6::Zero();
      Vec6 b = Vec6::Zero();
      for (const Correspondence& c : corr) {
        const Eigen::Vector3d p = T * source.col(c.source);
        const Eigen::Vector3d n = tg.normals.col(c.target);
        Vec6 J;
        J << p.cross(n), n;
        const double r = n.dot(p - tg.points.col(c.target));
        A += c.weight * J * J.transpose();
        b += c.weight * J * r;
      }
      const Eigen::LDLT<Mat6> ldlt(A);
      const Vec6 d = ldlt.solve(-b);
      if (ldlt.info() != Eigen::Success || !d.allFinite() || ldlt.vectorD().minCoeff() <= 1e-12 * A.trace()) {
        out.status = IcpStatus::kSolverFailure;
        out.message = "point-to-plane normal equations singular (degenerate geometry)";
        out.T_target_source = T;
        return out;
      }
      T_new = boxplus(T, d);
    }
    const double dr = rotationDistance(T_new, T), dt = translationDistance(T_new, T);
    T = T_new;
    if (s.gate_rmse_factor > 0.0)
      gate = std::max(s.min_correspondence_distance_m, std::min(gate, s.gate_rmse_factor * out.rmse_m));
    if (dr < s.convergence_rotation_rad && dt < s.convergence_translation_m) {
      out.converged = true;
      out.status = IcpStatus::kConverged;
      out.T_target_source = T;
      return out;
    }
  }
  out.T_target_source = T;
  out.status = IcpStatus::kMaxIterations;
  out.message = "no convergence within " + std::to_string(s.max_iterations) + " iterations";
  return out;
}

IcpResult icp(const Eigen::Matrix3Xf& source, const Eigen::Matrix3Xf& target, const SE3& T_init,
              const IcpSettings& settings) {
  const IcpTarget t(target, settings.method == IcpMethod::kPointToPlane, settings.normal_neighbors);
  return icp(source, t, T_init, settings);
}

}  // namespace rigcal

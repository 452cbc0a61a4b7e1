#include "rigcal/pipeline/candidate_search.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

#include "rigcal/pipeline/icp.h"

namespace rigcal {

namespace {

constexpr double kDeg = M_PI / 180.0;
/// Grid points this far outside a ball's radius still belong to it (rounding of the grid) [rad].
constexpr double kBallTolerance = 1e-9;

// Occupied directions of a set of unit normals (either sign): a latitude-longitude grid of
// `cell_deg` cells, each occupied cell dilated by one cell.
class DirectionSet {
 public:
  DirectionSet(const Eigen::Matrix3Xd& normals, double cell_deg) : cell_(cell_deg * kDeg) {
    rows_ = static_cast<int>(std::ceil(M_PI / cell_));
    cols_ = static_cast<int>(std::ceil(2.0 * M_PI / cell_));
    std::vector<char> hit(static_cast<std::size_t>(rows_ * cols_), 0);
    for (Eigen::Index i = 0; i < normals.cols(); ++i) {
      if (normals.col(i).squaredNorm() < kMinNormalSquaredNorm) continue;
      hit[cell(normals.col(i))] = 1;
      hit[cell(-normals.col(i))] = 1;
    }
    occupied_.assign(hit.size(), 0);
    for (int r = 0; r < rows_; ++r)
      for (int c = 0; c < cols_; ++c) {
        if (!hit[static_cast<std::size_t>(r * cols_ + c)]) continue;
        for (int dr = -1; dr <= 1; ++dr)
          for (int dc = -1; dc <= 1; ++dc) {
            const int rr = std::clamp(r + dr, 0, rows_ - 1), cc = (c + dc + cols_) % cols_;
            occupied_[static_cast<std::size_t>(rr * cols_ + cc)] = 1;
          }
      }
  }
  bool contains(const Vec3& n) const { return occupied_[cell(n)] != 0; }

 private:
  std::size_t cell(const Vec3& n) const {
    const int r = std::clamp(static_cast<int>(std::acos(std::clamp(n.z(), -1.0, 1.0)) / cell_), 0, rows_ - 1);
    const int c = std::clamp(static_cast<int>((std::atan2(n.y(), n.x()) + M_PI) / cell_), 0, cols_ - 1);
    return static_cast<std::size_t>(r * cols_ + c);
  }
  double cell_;
  int rows_ = 0, cols_ = 0;
  std::vector<char> occupied_;
};

}  // namespace

SearchResult searchCandidates(const std::vector<SE3>& candidates, const PlacedScans& scans, const BaseMap& map,
                              const InitialGuessSettings& s, std::optional<std::size_t> always,
                              double coarse_gate_m) {
  struct Scored {
    OverlapResult fit;
    std::size_t index;
  };
  std::vector<Scored> scored;
  for (std::size_t c = 0; c < candidates.size(); ++c)
    scored.push_back({overlapFit(scans.coarse, scans.poses, map, candidates[c], s.static_candidate_iterations,
                                 coarse_gate_m, kCandidateMinGateM, kCandidateHuberM, s.static_score_distance_m),
                      c});
  std::stable_sort(scored.begin(), scored.end(),
                   [](const Scored& x, const Scored& y) { return x.fit.share > y.fit.share; });
  SearchResult out;
  out.best.share = -1.0;
  out.best_coarse_share = scored.empty() ? 0.0 : scored[0].fit.share;
  const int refine = std::min<int>(s.static_refine_candidates, static_cast<int>(scored.size()));
  for (std::size_t r = 0; r < scored.size(); ++r) {
    if (static_cast<int>(r) >= refine && (!always || scored[r].index != *always)) continue;
    OverlapResult f = overlapFit(scans.coarse, scans.poses, map, scored[r].fit.X, kRefineIterations, kRefineCoarseGateM,
                                 kRefineCoarseMinGateM, kRefineHuberM, kRefinedScoreDistanceM);
    f = overlapFit(scans.fine, scans.poses, map, f.X, kRefineIterations, kRefineFineGateM, kRefineFineMinGateM,
                   kRefineHuberM, kRefinedScoreDistanceM);
    if (!f.ok) continue;
    const bool better = out.best.share < 0.0 || f.share > out.best.share + kCandidateShareTie ||
                        (always && f.share > out.best.share - kCandidateShareTie && scored[r].index < out.winner);
    if (better) {
      out.best = f;
      out.winner = scored[r].index;
    }
  }
  return out;
}

std::vector<SE3> gridRotationCandidates(const SE3& X0, double radius, double step) {
  const int n = static_cast<int>(std::floor(radius / step));
  std::vector<SE3> candidates;
  for (int a = -n; a <= n; ++a)
    for (int b = -n; b <= n; ++b)
      for (int c = -n; c <= n; ++c) {
        const Vec3 v = Vec3(a, b, c) * step;
        if (v.norm() <= radius + kBallTolerance) candidates.push_back(makeSE3(expSO3(v) * X0.linear(), X0.translation()));
      }
  return candidates;
}

std::vector<Mat3> normalRotationCandidates(const KeyframedCapture& cap, int k, const BaseMap& map,
                                           const InitialGuessSettings& s) {
  const KeyframedLidar& l = cap.lidars[k];
  const DirectionSet base(map.normals, s.normal_search_cell_deg);
  std::vector<Vec3> local;     // lidar normals, lidar frame
  std::vector<Mat3> to_world;  // R_W_B(j) of the keyframe each came from
  for (const std::size_t i : spreadIndices(l.scans.size(), s.normal_search_keyframes)) {
    const Eigen::Matrix3Xf pts = voxelDownsample(l.scans[i].points, kNormalSearchVoxelM);
    const NearestNeighbors tree(pts);
    const Eigen::Matrix3Xd n = planarNormals(pts, tree, kNormalSearchNeighbors);
    const Eigen::Index stride = std::max<Eigen::Index>(1, n.cols() / kNormalSearchNormalsPerScan);
    for (Eigen::Index c = 0; c < n.cols(); c += stride) {
      if (n.col(c).squaredNorm() < kMinNormalSquaredNorm) continue;
      local.push_back(n.col(c));
      to_world.push_back(cap.T_W_B[l.keyframe[i]].linear());
    }
  }
  struct Scored {
    double score;
    Mat3 R;
  };
  std::vector<Scored> scored;
  const double step = s.normal_search_step_deg * kDeg;
  const int n = static_cast<int>(std::floor(M_PI / step));
  for (int a = -n; a <= n; ++a)
    for (int b = -n; b <= n; ++b)
      for (int c = -n; c <= n; ++c) {
        const Vec3 v = Vec3(a, b, c) * step;
        if (v.norm() > M_PI + kBallTolerance) continue;
        const Mat3 R = expSO3(v);
        int hits = 0;
        for (std::size_t q = 0; q < local.size(); ++q) hits += base.contains(to_world[q] * (R * local[q]));
        scored.push_back({local.empty() ? 0.0 : static_cast<double>(hits) / local.size(), R});
      }
  std::stable_sort(scored.begin(), scored.end(), [](const Scored& x, const Scored& y) { return x.score > y.score; });
  std::vector<Mat3> out;
  for (const Scored& c : scored) {
    if (static_cast<int>(out.size()) >= s.normal_search_candidates) break;
    bool far = true;
    for (const Mat3& R : out) far = far && Eigen::AngleAxisd(R.transpose() * c.R).angle() >= s.normal_search_separation_deg * kDeg;
    if (far) out.push_back(c.R);
  }
  return out;
}

std::optional<Vec3> principalAxis(const std::vector<Mat3>& rotations) {
  Mat3 S = Mat3::Zero();
  for (const Mat3& R : rotations) {
    const Vec3 w = logSO3(R);
    S += w * w.transpose();
  }
  if (S.trace() < std::pow(kMinPrincipalAxisDeg * kDeg, 2)) return std::nullopt;
  const Eigen::SelfAdjointEigenSolver<Mat3> es(S);
  const Vec3 e = es.eigenvectors().col(2);
  double along = 0.0;
  for (const Mat3& R : rotations) along += e.dot(logSO3(R));
  return along < 0.0 ? Vec3(-e) : e;
}

std::vector<SE3> sweepAxisCandidates(const std::vector<MotionPair>& pairs, const Vec3& axis_a, const Vec3& axis_b,
                                     const InitialGuessSettings& s) {
  std::vector<SE3> candidates;
  const Mat3 R0 = Eigen::Quaterniond::FromTwoVectors(axis_b, axis_a).toRotationMatrix();
  const int n = std::max(1, static_cast<int>(std::lround(360.0 / s.axis_search_step_deg)));
  for (int q = 0; q < n; ++q) {
    const Mat3 R = expSO3(axis_a * (2.0 * M_PI * q / n)) * R0;
    Vec3 t = handEyeTranslation(pairs, R, Vec3::Zero());
    if (!t.allFinite() || t.norm() > s.max_rig_extent_m) t = Vec3::Zero();
    candidates.push_back(makeSE3(R, t));
  }
  return candidates;
}

}  // namespace rigcal

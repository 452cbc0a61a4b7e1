#include "rigcal/pipeline/candidate_search.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>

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
    buildTables();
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
  /// 1 when the direction n (either sign) is empty, else 0: a number to add, not a branch to take
  /// (whether a direction is occupied is a coin toss for the branch predictor).
  int miss(const Vec3& n) const { return 1 - occupied_[cell(n)]; }

 private:
  // The cell is row floor(acos(z) / cell) and column floor((atan2(y, x) + pi) / cell). The scoring
  // asks for it about 10^7 times, so two tables answer it without trigonometry: one over z and one
  // over a pseudo-angle of (x, y) that grows with the azimuth. An entry holds the row (column) its
  // whole interval, widened by kTableMargin, lies in, or -1 when a cell boundary crosses it; then
  // (and for y == 0, where atan2's sign of zero picks the column) the formula answers. The formula
  // is monotone in z and in the azimuth, so the tables give the formula's cell.
  static constexpr int kTableSize = 4096;
  static constexpr double kTableMargin = 1e-9;

  int row(double z) const { return std::clamp(static_cast<int>(std::acos(z) / cell_), 0, rows_ - 1); }
  int col(double x, double y) const {
    return std::clamp(static_cast<int>((std::atan2(y, x) + M_PI) / cell_), 0, cols_ - 1);
  }
  // In [0, 4), increasing with atan2(y, x) + pi, for y != 0: the azimuth of (-x, -y) measured
  // along the diamond |a| + |b| = 1.
  static double pseudoAngle(double x, double y) {
    const double a = -x, b = -y;
    if (b > 0.0) return a >= 0.0 ? b / (a + b) : 1.0 - a / (b - a);
    return a < 0.0 ? 2.0 - b / (-a - b) : 3.0 + a / (a - b);
  }
  void buildTables() {
    row_table_.resize(kTableSize);
    col_table_.resize(kTableSize);
    for (int i = 0; i < kTableSize; ++i) {
      const double z0 = -1.0 + 2.0 * i / kTableSize - kTableMargin, z1 = -1.0 + 2.0 * (i + 1) / kTableSize + kTableMargin;
      const int r0 = row(std::max(z0, -1.0)), r1 = row(std::min(z1, 1.0));
      row_table_[i] = r0 == r1 ? r0 : -1;
      // (x, y) on the diamond at pseudo-angle p, taken modulo 4.
      const auto at = [&](double p) {
        p = std::fmod(p + 4.0, 4.0);
        const double a = p < 2.0 ? 1.0 - p : p - 3.0;
        const double b = p < 1.0 ? p : p < 3.0 ? 2.0 - p : p - 4.0;
        return col(-a, -b);
      };
      const int c0 = at(4.0 * i / kTableSize - kTableMargin), c1 = at(4.0 * (i + 1) / kTableSize + kTableMargin);
      col_table_[i] = c0 == c1 ? c0 : -1;
    }
  }
  std::size_t cell(const Vec3& n) const {
    if (!n.allFinite()) return 0;
    const double z = std::clamp(n.z(), -1.0, 1.0);
    int r = row_table_[std::min(kTableSize - 1, static_cast<int>((z + 1.0) * (kTableSize / 2)))];
    if (r < 0) r = row(z);
    int c = n.y() != 0.0 ? col_table_[std::min(kTableSize - 1, static_cast<int>(pseudoAngle(n.x(), n.y()) * (kTableSize / 4)))] : -1;
    if (c < 0) c = col(n.x(), n.y());
    return static_cast<std::size_t>(r * cols_ + c);
  }
  double cell_;
  int rows_ = 0, cols_ = 0;
  std::vector<int> row_table_, col_table_;
  std::vector<char> occupied_;
};

// Density of a set of unit normals (either sign) over directions: counts in cubic cells of edge
// about cell_deg on the unit sphere (integer lookups, no trigonometry), summed over each cell's
// 3 x 3 x 3 neighbourhood and divided by the largest sum, so 1 is the most common direction.
class DirectionDensity {
 public:
  DirectionDensity(const Eigen::Matrix3Xd& normals, double cell_deg)
      : h_(2.0 * std::sin(0.5 * cell_deg * kDeg)), n_(static_cast<int>(std::ceil(2.0 / h_)) + 1) {
    std::vector<float> count(static_cast<std::size_t>(n_) * n_ * n_, 0.0f);
    for (Eigen::Index i = 0; i < normals.cols(); ++i) {
      if (normals.col(i).squaredNorm() < kMinNormalSquaredNorm) continue;
      count[cell(normals.col(i))] += 1.0f;
      count[cell(-normals.col(i))] += 1.0f;
    }
    density_.assign(count.size(), 0.0f);
    float top = 0.0f;
    for (int a = 0; a < n_; ++a)
      for (int b = 0; b < n_; ++b)
        for (int c = 0; c < n_; ++c) {
          float sum = 0.0f;
          for (int da = -1; da <= 1; ++da)
            for (int db = -1; db <= 1; ++db)
              for (int dc = -1; dc <= 1; ++dc) {
                const int x = a + da, y = b + db, z = c + dc;
                if (x < 0 || y < 0 || z < 0 || x >= n_ || y >= n_ || z >= n_) continue;
                sum += count[index(x, y, z)];
              }
          density_[index(a, b, c)] = sum;
          top = std::max(top, sum);
        }
    if (top > 0.0f)
      for (float& d : density_) d /= top;
  }
  float operator()(const Vec3& n) const { return density_[cell(n)]; }

 private:
  std::size_t index(int a, int b, int c) const { return (static_cast<std::size_t>(a) * n_ + b) * n_ + c; }
  std::size_t cell(const Vec3& n) const {
    auto i = [&](double v) { return std::clamp(static_cast<int>((v + 1.0) / h_), 0, n_ - 1); };
    return index(i(n.x()), i(n.y()), i(n.z()));
  }
  double h_;
  int n_;
  std::vector<float> density_;
};

// fn(i) for every i in [0, n) on the budget's own threads, each taking the next index when it is
// free (candidates differ in cost); while indices are left, the calling thread also takes any
// thread its pool has spare, so a step gains the cores a finished lidar gave back even when it
// began before. fn writes only to slot i, so the results do not depend on the thread count or the
// order.
template <class Fn>
void forEachIndex(std::size_t n, const ThreadBudget& threads, Fn&& fn) {
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
    for (std::size_t i = next++; i < n; i = next++) fn(i);
  };
  std::vector<std::thread> helpers;
  for (std::size_t t = 1; t < std::min<std::size_t>(n, static_cast<std::size_t>(threads.own)); ++t)
    helpers.emplace_back(work);
  int borrowed = 0;
  for (std::size_t i = next++; i < n; i = next++) {
    if (threads.pool && next < n && threads.pool->take(1) == 1) {
      helpers.emplace_back(work);
      ++borrowed;
    }
    fn(i);
  }
  for (std::thread& h : helpers) h.join();
  if (threads.pool) threads.pool->give(borrowed);
}

// The rotations Exp(v) R0 (Exp(v) without R0) for v on a cubic grid of `step` [rad] inside the
// ball of `radius` [rad], in grid order.
std::vector<Mat3> rotationGrid(double step, double radius, const std::optional<Mat3>& R0) {
  std::vector<Mat3> grid;
  const int n = static_cast<int>(std::floor(radius / step));
  for (int a = -n; a <= n; ++a)
    for (int b = -n; b <= n; ++b)
      for (int c = -n; c <= n; ++c) {
        const Vec3 v = Vec3(a, b, c) * step;
        if (v.norm() > radius + kBallTolerance) continue;
        grid.push_back(R0 ? Mat3(expSO3(v) * *R0) : expSO3(v));
      }
  return grid;
}

// rotationGrid's rotations, each with its score(R) (scored in parallel), best first (stable: grid
// order on ties).
template <class Score>
std::vector<std::pair<double, Mat3>> scoredGrid(double step, double radius, const std::optional<Mat3>& R0,
                                                const ThreadBudget& threads, Score&& score) {
  std::vector<std::pair<double, Mat3>> scored;
  for (const Mat3& R : rotationGrid(step, radius, R0)) scored.push_back({0.0, R});
  forEachIndex(scored.size(), threads, [&](std::size_t i) { scored[i].first = score(scored[i].second); });
  std::stable_sort(scored.begin(), scored.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
  return scored;
}

// The best `count` rotations of a best-first list at least `separation` [rad] apart.
std::vector<Mat3> separatedBest(const std::vector<std::pair<double, Mat3>>& scored, int count, double separation) {
  std::vector<Mat3> out;
  for (const auto& c : scored) {
    if (static_cast<int>(out.size()) >= count) break;
    bool far = true;
    for (const Mat3& R : out) far = far && Eigen::AngleAxisd(R.transpose() * c.second).angle() >= separation;
    if (far) out.push_back(c.second);
  }
  return out;
}

// A lidar's normals from several keyframes, in blocks by keyframe with its R_W_B(j): a rotation
// R turns block j into the world by one product R_W_B(j) R, not one per normal.
struct KeyframeNormals {
  std::vector<Mat3> to_world;
  std::vector<std::vector<Vec3>> blocks;
  std::size_t size() const {
    std::size_t n = 0;
    for (const auto& b : blocks) n += b.size();
    return n;
  }
  // The mean of score(R_W_B(j) R n) over every normal n; 0 without normals.
  template <class Score>
  double mean(const Mat3& R, Score&& score) const {
    double sum = 0.0;
    for (std::size_t j = 0; j < blocks.size(); ++j) {
      const Mat3 M = to_world[j] * R;
      for (const Vec3& n : blocks[j]) sum += score(Vec3(M * n));
    }
    const std::size_t n = size();
    return n == 0 ? 0.0 : sum / static_cast<double>(n);
  }
};

// Lidar k's planar normals (kNormalSearchVoxelM voxels, kNormalSearchNeighbors neighbours) from
// `keyframes` keyframes spread over the capture. Of a keyframe's cols downsampled points, only
// every stride(cols)-th column's normal is computed (each costs a k-nearest search and an
// eigen-decomposition, and the SO(3) search keeps a few hundred of tens of thousands); of those,
// the valid ones thinned by keep(valid, count): keep the valid-th valid one, of count.
template <class Stride, class Keep>
KeyframeNormals keyframeNormals(const KeyframedCapture& cap, int k, int keyframes, Stride&& stride, Keep&& keep) {
  const KeyframedLidar& l = cap.lidars[k];
  KeyframeNormals out;
  for (const std::size_t i : spreadIndices(l.scans.size(), keyframes)) {
    const Eigen::Matrix3Xf pts = voxelDownsample(l.scans[i].points, kNormalSearchVoxelM);
    const NearestNeighbors tree(pts);
    std::vector<Vec3> valid;
    for (Eigen::Index c = 0, every = std::max<Eigen::Index>(1, stride(pts.cols())); c < pts.cols(); c += every) {
      const Vec3 n = planarNormal(pts, tree, kNormalSearchNeighbors, c);
      if (n.squaredNorm() >= kMinNormalSquaredNorm) valid.push_back(n);
    }
    out.to_world.push_back(cap.T_W_B[l.keyframe[i]].linear());
    out.blocks.emplace_back();
    for (std::size_t v = 0; v < valid.size(); ++v)
      if (keep(v, valid.size())) out.blocks.back().push_back(valid[v]);
  }
  return out;
}

// separatedBest(grid scored by the share of `local`'s normals, turned by R_W_B(j) R, that fall on
// an occupied direction of `base`), computed exactly without counting every normal of every
// rotation. A score is hits / n, an integer over n, so it orders the grid by its misses (grid
// order on ties) whatever order the normals are counted in. Those with at most m misses are a
// prefix of that order; when the separated picks from that prefix alone reach `count`, they are
// the picks from the whole grid, and a rotation is counted only until its (m + 1)-th miss. m
// starts at 0 and doubles until the prefix is enough (at m >= n it is the whole grid). The
// normals are counted in runs of kOccupancyRun, round robin over the keyframes, so that a
// rotation meets its misses from every keyframe early; each run turns by one product R_W_B(j) R.
std::vector<Mat3> bestOccupancy(const std::vector<Mat3>& grid, const KeyframeNormals& local, const DirectionSet& base,
                                int count, double separation, const ThreadBudget& threads) {
  constexpr std::size_t kOccupancyRun = 16;
  struct Run {
    std::size_t block, begin, end;
  };
  std::size_t longest = 0;
  for (const auto& block : local.blocks) longest = std::max(longest, block.size());
  std::vector<Run> runs;
  for (std::size_t begin = 0; begin < longest; begin += kOccupancyRun)
    for (std::size_t j = 0; j < local.blocks.size(); ++j)
      if (begin < local.blocks[j].size())
        runs.push_back({j, begin, std::min(begin + kOccupancyRun, local.blocks[j].size())});
  const long n = static_cast<long>(local.size());
  struct Count {
    std::size_t next_run = 0;
    long misses = 0;
  };
  std::vector<Count> counts(grid.size());
  for (long m = 0;; m = std::max(1L, 2 * m)) {
    forEachIndex(grid.size(), threads, [&](std::size_t i) {
      Count& c = counts[i];
      for (; c.next_run < runs.size() && c.misses <= m; ++c.next_run) {
        const Run& run = runs[c.next_run];
        const Mat3 M = local.to_world[run.block] * grid[i];
        const std::vector<Vec3>& block = local.blocks[run.block];
        for (std::size_t q = run.begin; q < run.end; ++q) c.misses += base.miss(Vec3(M * block[q]));
      }
    });
    std::vector<std::pair<double, Mat3>> prefix;
    std::vector<std::size_t> order;
    for (std::size_t i = 0; i < grid.size(); ++i)
      if (counts[i].next_run == runs.size() && counts[i].misses <= m) order.push_back(i);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t x, std::size_t y) { return counts[x].misses < counts[y].misses; });
    for (const std::size_t i : order)
      prefix.push_back({n == 0 ? 0.0 : static_cast<double>(n - counts[i].misses) / static_cast<double>(n), grid[i]});
    std::vector<Mat3> picks = separatedBest(prefix, count, separation);
    if (static_cast<int>(picks.size()) >= count || m >= n) return picks;
  }
}

}  // namespace

SearchResult searchCandidates(const std::vector<SE3>& candidates, const PlacedScans& scans, const BaseMap& map,
                              const InitialGuessSettings& s, std::optional<std::size_t> always,
                              double coarse_gate_m, double fine_share_margin, ThreadBudget threads) {
  // Every fit is independent: each stage fits its candidates in parallel, then picks in order.
  struct Fit {
    OverlapResult fit;
    std::size_t index;
  };
  const auto better_share = [](const Fit& x, const Fit& y) {
    return x.fit.share > y.fit.share || (x.fit.share == y.fit.share && x.index < y.index);
  };
  // Successive halving (Jamieson and Talwalkar 2016): every candidate takes one step, then the
  // better half by share goes on while the steps double, up to static_candidate_iterations; never
  // fewer than kHalvingFloorPerRefined x static_refine_candidates go on, and `always` always does.
  // A fit run in instalments ends where one run at once does, so the halving only decides which
  // candidates are ranked after the last instalment. These first fits' wide gates query the
  // coarse map (the coarse scans' resolution).
  const BaseMap& coarse_map = map.coarse ? *map.coarse : map;
  std::vector<std::optional<OverlapFit>> fits(candidates.size());
  forEachIndex(candidates.size(), threads, [&](std::size_t c) {
    fits[c].emplace(scans.coarse, scans.poses, coarse_map, candidates[c], coarse_gate_m, kCandidateMinGateM, kCandidateHuberM,
                    s.static_score_distance_m);
  });
  const std::size_t min_on =
      static_cast<std::size_t>(std::max(1, kHalvingFloorPerRefined * s.static_refine_candidates));
  std::vector<Fit> scored;
  for (std::size_t c = 0; c < candidates.size(); ++c) scored.push_back({OverlapResult{}, c});
  const int total = s.static_candidate_iterations;
  for (int done = 0, until = std::min(1, total);; until = std::min(2 * until, total)) {
    forEachIndex(scored.size(), threads, [&](std::size_t r) {
      OverlapFit& f = *fits[scored[r].index];
      f.run(until - done);
      scored[r].fit = f.result();
    });
    done = until;
    std::sort(scored.begin(), scored.end(), better_share);
    if (done >= total) break;
    const std::size_t keep = std::max(min_on, (scored.size() + 1) / 2);
    std::vector<Fit> on;
    for (std::size_t r = 0; r < scored.size(); ++r)
      if (r < keep || (always && scored[r].index == *always)) on.push_back(scored[r]);
    scored = std::move(on);
  }
  SearchResult out;
  out.best.share = -1.0;
  out.best_coarse_share = scored.empty() ? 0.0 : scored[0].fit.share;
  const int refine = std::min<int>(s.static_refine_candidates, static_cast<int>(scored.size()));
  std::vector<Fit> coarse;
  for (std::size_t r = 0; r < scored.size(); ++r)
    if (static_cast<int>(r) < refine || (always && scored[r].index == *always)) coarse.push_back(scored[r]);
  forEachIndex(coarse.size(), threads, [&](std::size_t r) {
    coarse[r].fit = overlapFit(scans.coarse, scans.poses, map, coarse[r].fit.X, kRefineIterations, kRefineCoarseGateM,
                               kRefineCoarseMinGateM, kRefineHuberM, kRefinedScoreDistanceM);
  });
  double best_coarse = -1.0;
  for (const Fit& c : coarse) best_coarse = std::max(best_coarse, c.fit.share);
  std::vector<Fit> fine;
  for (const Fit& c : coarse)
    if (!(c.fit.share < best_coarse - fine_share_margin) || (always && c.index == *always)) fine.push_back(c);
  forEachIndex(fine.size(), threads, [&](std::size_t r) {
    fine[r].fit = overlapFit(scans.fine, scans.poses, map, fine[r].fit.X, kRefineIterations, kRefineFineGateM,
                             kRefineFineMinGateM, kRefineHuberM, kRefinedScoreDistanceM);
  });
  for (const Fit& c : fine) {
    const OverlapResult& f = c.fit;
    if (!f.ok) continue;
    const bool better = out.best.share < 0.0 || f.share > out.best.share + kCandidateShareTie ||
                        (always && f.share > out.best.share - kCandidateShareTie && c.index < out.winner);
    if (better) {
      out.best = f;
      out.winner = c.index;
    }
  }
  return out;
}

std::vector<Mat3> normalRotationCandidates(const KeyframedCapture& cap, int k, const BaseMap& map,
                                           const InitialGuessSettings& s, ThreadBudget threads) {
  const DirectionSet base(map.normals, s.normal_search_cell_deg);
  // Every stride-th column (about kNormalSearchNormalsPerScan per scan), where valid.
  const KeyframeNormals local = keyframeNormals(
      cap, k, s.normal_search_keyframes, [](Eigen::Index cols) { return cols / kNormalSearchNormalsPerScan; },
      [](std::size_t, std::size_t) { return true; });
  return bestOccupancy(rotationGrid(s.normal_search_step_deg * kDeg, M_PI, std::nullopt), local, base,
                       s.normal_search_candidates, s.normal_search_separation_deg * kDeg, threads);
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

std::vector<Mat3> staticNormalRotationCandidates(const KeyframedCapture& cap, int k, const BaseMap& map, const Mat3& R0,
                                                 double radius, const InitialGuessSettings& s, ThreadBudget threads) {
  const DirectionDensity base(map.normals, s.normal_search_cell_deg);
  // Every stride-th valid normal (about kStaticSearchNormals per scan).
  const KeyframeNormals local = keyframeNormals(
      cap, k, s.normal_search_keyframes, [](Eigen::Index) { return 1; },
      [](std::size_t valid, std::size_t count) {
        return valid % std::max<std::size_t>(1, count / static_cast<std::size_t>(kStaticSearchNormals)) == 0;
      });
  const auto scored = scoredGrid(s.static_search_step_deg * kDeg, radius, R0, threads, [&](const Mat3& R) {
    return local.mean(R, [&](const Vec3& w) { return static_cast<double>(base(w)); });
  });
  return separatedBest(scored, s.static_search_candidates, s.normal_search_separation_deg * kDeg);
}

}  // namespace rigcal

#include "rigcal/core/voxel/voxel_cut.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

#include "rigcal/core/voxel/cluster_builder.h"

namespace rigcal {

VoxelShape classifyScatter(const Mat3& A, double plane_threshold, double line_floor, Vec3* eigenvalues) {
  const Eigen::SelfAdjointEigenSolver<Mat3> es(A, Eigen::EigenvaluesOnly);
  const Vec3 lambda = es.eigenvalues().cwiseMax(0.0);  // ascending: lambda_3, lambda_2, lambda_1
  if (eigenvalues) *eigenvalues = lambda;
  const double l3 = lambda(0), l2 = lambda(1), l1 = lambda(2);
  if (!(l1 > 0.0) || l2 < line_floor * l1) return VoxelShape::kLine;
  if (l3 < plane_threshold * l2) return VoxelShape::kPlane;
  return VoxelShape::kNeither;
}

namespace {

class Cutter {
 public:
  Cutter(const VoxelCutContext& ctx, const Vec3& root_center, VoxelCutScratch* scratch, VoxelCutOutput* out)
      : ctx_(ctx), s_(*ctx.settings), root_center_(root_center), scratch_(*scratch), out_(*out) {}

  void cut(std::size_t begin, std::size_t end, const Vec3& center, double half, int depth) {
    const std::size_t n = end - begin;
    if (n < static_cast<std::size_t>(s_.min_points)) return reject(VoxelRejection::kTooFewPoints, n);
    if (countScans(scratch_.refs, begin, end) < s_.min_scans) return reject(VoxelRejection::kTooFewScans, n);

    // World scatter of the voxel's points about its centre (|q| <= L keeps the digits), eq. 16.
    const Vec3 shift = center - root_center_;
    Mat3 P = Mat3::Zero();
    Vec3 v = Vec3::Zero();
    for (std::size_t i = begin; i < end; ++i) {
      const Vec3 q = scratch_.world[i] - shift;
      P.noalias() += q * q.transpose();
      v += q;
      scratch_.octant[i] = static_cast<unsigned char>((q.x() >= 0.0) | ((q.y() >= 0.0) << 1) | ((q.z() >= 0.0) << 2));
    }
    const double N = static_cast<double>(n);
    const Vec3 m = v / N;
    const VoxelShape shape = classifyScatter(P / N - m * m.transpose(), s_.plane_threshold, s_.line_floor);

    if (shape == VoxelShape::kPlane) {
      std::size_t kept = n;
      if (s_.outlier_sigma <= 0.0 || trimPlane(begin, end, center, P, v, &kept)) {
        if (kept < n) reject(VoxelRejection::kOutliers, n - kept);
        return emit(begin, begin + kept, FeatureKind::kPlane);
      }
      // What remains after trimming is no plane (or too small): treat the voxel as not planar.
    }
    if (shape == VoxelShape::kLine && s_.edge_features) return emit(begin, end, FeatureKind::kEdge);
    if (depth >= s_.max_depth)
      return reject(shape == VoxelShape::kLine ? VoxelRejection::kLineLike : VoxelRejection::kNotPlanar, n);

    // Split into 8 children by a stable counting sort on the octant, so each child's refs stay
    // sorted by (scan, point) and the output does not depend on anything but the input.
    std::array<std::size_t, 9> start{};
    for (std::size_t i = begin; i < end; ++i) ++start[scratch_.octant[i] + 1];
    for (int c = 0; c < 8; ++c) start[c + 1] += start[c];
    std::array<std::size_t, 8> fill{};
    for (int c = 0; c < 8; ++c) fill[c] = begin + start[c];
    for (std::size_t i = begin; i < end; ++i) {
      const std::size_t to = fill[scratch_.octant[i]]++;
      scratch_.tmp[to] = scratch_.refs[i];
      scratch_.tmp_world[to] = scratch_.world[i];
    }
    std::copy(scratch_.tmp.begin() + begin, scratch_.tmp.begin() + end, scratch_.refs.begin() + begin);
    std::copy(scratch_.tmp_world.begin() + begin, scratch_.tmp_world.begin() + end, scratch_.world.begin() + begin);
    const double h = 0.5 * half;
    for (int c = 0; c < 8; ++c) {
      const Vec3 child = center + Vec3((c & 1) ? h : -h, (c & 2) ? h : -h, (c & 4) ? h : -h);
      cut(begin + start[c], begin + start[c + 1], child, h, depth + 1);
    }
  }

 private:
  // Drops the points farther than outlier_sigma RMS thicknesses from the voxel's plane and refits,
  // until nothing changes (outlier_iterations at most). On success the kept refs are moved (stably) to the front of [begin, end) and
  // *kept is their count; on failure (the rest is too small or not a plane) nothing is reordered.
  bool trimPlane(std::size_t begin, std::size_t end, const Vec3& center, Mat3 P, Vec3 v, std::size_t* kept) {
    std::fill(scratch_.keep.begin() + begin, scratch_.keep.begin() + end, 1);
    const Vec3 shift = center - root_center_;
    std::size_t n = end - begin;
    for (int iteration = 0; iteration < s_.outlier_iterations; ++iteration) {
      const Vec3 m = v / static_cast<double>(n);
      const Eigen::SelfAdjointEigenSolver<Mat3> es(P / static_cast<double>(n) - m * m.transpose());
      const Vec3 normal = es.eigenvectors().col(0);
      const double limit = s_.outlier_sigma * std::sqrt(std::max(es.eigenvalues()(0), 0.0));
      std::size_t dropped = 0;
      for (std::size_t i = begin; i < end; ++i) {
        if (!scratch_.keep[i]) continue;
        const Vec3 q = scratch_.world[i] - shift;
        if (std::abs(normal.dot(q - m)) <= limit) continue;
        scratch_.keep[i] = 0;
        P.noalias() -= q * q.transpose();
        v -= q;
        ++dropped;
      }
      n -= dropped;
      if (dropped == 0 || n < static_cast<std::size_t>(s_.min_points)) break;
    }
    if (n < static_cast<std::size_t>(s_.min_points)) return false;
    const Vec3 m = v / static_cast<double>(n);
    if (classifyScatter(P / static_cast<double>(n) - m * m.transpose(), s_.plane_threshold, s_.line_floor) !=
        VoxelShape::kPlane)
      return false;
    std::size_t out = begin;
    for (std::size_t i = begin; i < end; ++i)
      if (scratch_.keep[i]) scratch_.tmp[out++] = scratch_.refs[i];
    if (countScans(scratch_.tmp, begin, out) < s_.min_scans) return false;
    std::copy(scratch_.tmp.begin() + begin, scratch_.tmp.begin() + out, scratch_.refs.begin() + begin);
    *kept = n;
    return true;
  }

  Vec3 lidarPoint(const PointRef& r) const { return ctx_.scans[r.scan]->points.col(r.point).cast<double>(); }

  static int countScans(const std::vector<PointRef>& refs, std::size_t begin, std::size_t end) {
    int count = 0;
    for (std::size_t i = begin; i < end; ++i)
      if (i == begin || refs[i].scan != refs[i - 1].scan) ++count;
    return count;
  }

  void reject(VoxelRejection why, std::size_t n) {
    ++out_.rejected_voxels[static_cast<int>(why)];
    out_.rejected_points[static_cast<int>(why)] += n;
  }

  // One cluster per observing scan, in that scan's lidar frame (eq. 23) with its noise moments.
  // The refs are sorted by scan, and scan indices by (keyframe, lidar), so the observations come
  // out sorted as Feature requires.
  void emit(std::size_t begin, std::size_t end, FeatureKind kind) {
    Feature feature;
    feature.kind = kind;
    FeatureLabels labels;
    std::vector<std::vector<std::uint32_t>> indices;
    std::size_t i = begin;
    while (i < end) {
      const std::uint32_t s = scratch_.refs[i].scan;
      if (s_.keep_point_indices) indices.emplace_back();
      const int lidar = ctx_.lidar[s];
      ClusterBuilder cluster;
      NoiseAccumulator noise(ctx_.noise[static_cast<std::size_t>(lidar)]);
      for (; i < end && scratch_.refs[i].scan == s; ++i) {
        const Vec3 p_L = lidarPoint(scratch_.refs[i]);
        cluster.add(p_L);
        if (s_.noise_moments) noise.add(p_L);
        if (s_.keep_point_indices) indices.back().push_back(scratch_.refs[i].point);
        if (ctx_.has_labels) countLabel(ctx_.scans[s]->label[scratch_.refs[i].point], &labels);
      }
      feature.observations.push_back(ClusterObservation{ctx_.keyframe[s], lidar, cluster.finish(),
                                                             s_.noise_moments ? noise.finish() : ClusterNoise{}});
    }
    std::sort(labels.begin(), labels.end(), [](const LabelCount& a, const LabelCount& b) { return a.label < b.label; });
    std::uint32_t best = 0;
    for (const LabelCount& c : labels)
      if (c.label >= 0 && c.count > best) {
        best = c.count;
        feature.label = c.label;
      }
    out_.features.push_back(std::move(feature));
    out_.labels.push_back(std::move(labels));
    if (s_.keep_point_indices) out_.point_indices.push_back(std::move(indices));
  }

  static void countLabel(std::int32_t label, FeatureLabels* labels) {
    for (LabelCount& c : *labels)
      if (c.label == label) {
        ++c.count;
        return;
      }
    labels->push_back(LabelCount{label, 1});
  }

  const VoxelCutContext& ctx_;
  const VoxelSettings& s_;
  const Vec3 root_center_;
  VoxelCutScratch& scratch_;
  VoxelCutOutput& out_;
};

}  // namespace

void cutRootVoxel(const VoxelCutContext& ctx, const VoxelGrid::Root& root, double root_size_m,
                  VoxelCutScratch* scratch, VoxelCutOutput* out) {
  // The cut reorders refs, so it works on a transient copy of the root's (8-byte) references.
  // World coordinates (about the root centre) are computed once per point and moved with the
  // refs through the split, so no depth transforms a point again.
  const std::size_t n = root.refs.size();
  const double half = 0.5 * root_size_m;
  const Vec3 center = Vec3(root.key.x, root.key.y, root.key.z) * root_size_m + Vec3::Constant(half);
  scratch->refs.assign(root.refs.begin(), root.refs.end());
  scratch->tmp.resize(n);
  scratch->octant.resize(n);
  scratch->keep.resize(n);
  scratch->world.resize(n);
  scratch->tmp_world.resize(n);
  // A root's points lie scattered through the scans' arrays: fetching ahead hides the misses.
  constexpr std::size_t kAhead = 8;
  for (std::size_t i = 0; i < n; ++i) {
    if (i + kAhead < n) {
      const PointRef& a = root.refs[i + kAhead];
      __builtin_prefetch(ctx.scans[a.scan]->points.col(a.point).data());
    }
    const PointRef& r = root.refs[i];
    scratch->world[i] = ctx.R_W_L[r.scan] * ctx.scans[r.scan]->points.col(r.point).cast<double>() + (ctx.t_W_L[r.scan] - center);
  }
  Cutter(ctx, center, scratch, out).cut(0, n, center, half, 0);
}

}  // namespace rigcal

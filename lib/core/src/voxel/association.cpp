#include "rigcal/core/voxel/association.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <numeric>
#include <thread>

#include "rigcal/core/voxel/voxel_cut.h"

namespace rigcal {

namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

AssociationResult invalid(std::string message) {
  AssociationResult r;
  r.status = AssociationStatus::kInvalidInput;
  r.message = std::move(message);
  return r;
}

// Checks the input and orders the scans by (keyframe, lidar): scan index order is then the
// observation order every Feature needs.
bool prepare(const AssociationInput& in, const VoxelSettings& settings, VoxelCutContext* ctx, std::string* why) {
  std::vector<std::size_t> order(in.scans.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  for (const ScanRef& s : in.scans) {
    if (!s.scan) return (*why = "a ScanRef has no scan"), false;
    if (s.keyframe < 0 || static_cast<std::size_t>(s.keyframe) >= in.T_W_B.size())
      return (*why = "ScanRef keyframe " + std::to_string(s.keyframe) + " has no pose in T_W_B (size " +
                     std::to_string(in.T_W_B.size()) + ")"), false;
    if (s.lidar < 0 || static_cast<std::size_t>(s.lidar) >= in.T_B_L.size())
      return (*why = "ScanRef lidar " + std::to_string(s.lidar) + " has no extrinsic in T_B_L (size " +
                     std::to_string(in.T_B_L.size()) + ")"), false;
    if (s.scan->hasLabels() && s.scan->label.size() != s.scan->size())
      return (*why = "a scan has " + std::to_string(s.scan->label.size()) + " labels for " +
                     std::to_string(s.scan->size()) + " points"), false;
    if (s.scan->size() > 0xffffffffu) return (*why = "a scan has more than 2^32 points"), false;
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const ScanRef &x = in.scans[a], &y = in.scans[b];
    return x.keyframe != y.keyframe ? x.keyframe < y.keyframe : x.lidar < y.lidar;
  });
  for (std::size_t i = 1; i < order.size(); ++i) {
    const ScanRef &x = in.scans[order[i - 1]], &y = in.scans[order[i]];
    if (x.keyframe == y.keyframe && x.lidar == y.lidar)
      return (*why = "two scans for keyframe " + std::to_string(x.keyframe) + ", lidar " + std::to_string(x.lidar)),
             false;
  }
  ctx->settings = &settings;
  ctx->has_labels = !in.scans.empty();
  for (std::size_t i : order) {
    const ScanRef& s = in.scans[i];
    const SE3 G = in.T_W_B[static_cast<std::size_t>(s.keyframe)] * in.T_B_L[static_cast<std::size_t>(s.lidar)];
    ctx->scans.push_back(s.scan);
    ctx->keyframe.push_back(s.keyframe);
    ctx->lidar.push_back(s.lidar);
    ctx->R_W_L.push_back(G.linear());
    ctx->t_W_L.push_back(G.translation());
    ctx->has_labels = ctx->has_labels && s.scan->hasLabels();
  }
  ctx->noise.resize(in.T_B_L.size());
  for (std::size_t k = 0; k < in.T_B_L.size() && k < settings.noise_models.size(); ++k)
    ctx->noise[k] = settings.noise_models[k];
  return true;
}

void summarise(const VoxelCutContext& ctx, std::size_t num_lidars, AssociationResult* r) {
  AssociationStats& st = r->stats;
  for (const Scan* s : ctx.scans) st.num_points += s->size();
  st.features_per_lidar.assign(num_lidars, 0);
  st.points_used_per_lidar.assign(num_lidars, 0);
  st.features_per_lidar_pair.assign(num_lidars, std::vector<int>(num_lidars, 0));
  std::vector<char> seen(num_lidars);
  for (const Feature& f : r->features) {
    (f.kind == FeatureKind::kPlane ? st.num_plane_features : st.num_edge_features)++;
    std::fill(seen.begin(), seen.end(), 0);
    for (const ClusterObservation& o : f.observations) {
      const auto k = static_cast<std::size_t>(o.lidar);
      seen[k] = 1;
      st.points_used_per_lidar[k] += static_cast<std::size_t>(o.cluster.N);
      st.points_used += static_cast<std::size_t>(o.cluster.N);
    }
    for (std::size_t k = 0; k < num_lidars; ++k) {
      if (!seen[k]) continue;
      ++st.features_per_lidar[k];
      for (std::size_t l = 0; l < num_lidars; ++l)
        if (seen[l]) ++st.features_per_lidar_pair[k][l];
    }
  }
}

// Cuts every root voxel, in parallel over voxels: worker threads take voxels from a shared counter
// and write each voxel's output into its own slot, so the concatenation in key order is the same
// for any thread count.
void cutAll(const VoxelCutContext& ctx, const VoxelGrid& grid, int num_threads, AssociationResult* r) {
  const std::vector<std::uint32_t> order = grid.sortedOrder();
  std::vector<VoxelCutOutput> outputs(order.size());
  std::atomic<std::size_t> next{0};
  auto worker = [&]() {
    VoxelCutScratch scratch;
    for (std::size_t i = next++; i < order.size(); i = next++)
      cutRootVoxel(ctx, grid.roots()[order[i]], grid.rootSize(), &scratch, &outputs[i]);
  };
  const int extra = std::max(0, std::min(num_threads, static_cast<int>(order.size())) - 1);
  std::vector<std::thread> threads;
  threads.reserve(static_cast<std::size_t>(extra));
  for (int t = 0; t < extra; ++t) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();

  std::size_t total = 0;
  for (const VoxelCutOutput& o : outputs) total += o.features.size();
  r->features.reserve(total);
  r->labels.reserve(total);
  for (VoxelCutOutput& o : outputs) {
    std::move(o.features.begin(), o.features.end(), std::back_inserter(r->features));
    std::move(o.labels.begin(), o.labels.end(), std::back_inserter(r->labels));
    std::move(o.point_indices.begin(), o.point_indices.end(), std::back_inserter(r->point_indices));
    for (int k = 0; k < kNumVoxelRejections; ++k) {
      r->stats.rejected_voxels[static_cast<std::size_t>(k)] += o.rejected_voxels[static_cast<std::size_t>(k)];
      r->stats.rejected_points[static_cast<std::size_t>(k)] += o.rejected_points[static_cast<std::size_t>(k)];
    }
  }
}

}  // namespace

AssociationResult VoxelAssociator::run(const AssociationInput& input, const VoxelSettings& settings) {
  std::string why;
  if (!settings.isValid(&why)) return invalid("invalid voxel settings: " + why);
  VoxelCutContext ctx;
  if (!prepare(input, settings, &ctx, &why)) return invalid(why);

  AssociationResult result;
  const auto t0 = Clock::now();
  std::vector<SE3> G(ctx.scans.size());
  for (std::size_t s = 0; s < G.size(); ++s) {
    G[s].linear() = ctx.R_W_L[s];
    G[s].translation() = ctx.t_W_L[s];
    G[s].makeAffine();
  }
  if (grid_.compatible(ctx.scans, settings.root_voxel_size_m)) {
    result.stats.scans_reinserted = grid_.update(G, settings.grid_reuse_tolerance_m);
  } else {
    grid_.build(ctx.scans, G, settings.root_voxel_size_m);
    result.stats.grid_rebuilt = true;
    result.stats.scans_reinserted = static_cast<int>(ctx.scans.size());
  }
  result.stats.num_root_voxels = grid_.roots().size();
  result.stats.grid_time_s = secondsSince(t0);

  const auto t1 = Clock::now();
  cutAll(ctx, grid_, settings.num_threads, &result);
  summarise(ctx, input.T_B_L.size(), &result);
  result.stats.cut_time_s = secondsSince(t1);
  return result;
}

AssociationResult associateVoxels(const AssociationInput& input, const VoxelSettings& settings) {
  VoxelAssociator associator(settings);
  return associator.associate(input);
}

}  // namespace rigcal

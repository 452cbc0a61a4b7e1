// Throughput of the voxel association on the sample sweep (car-roof-4 in the room, 24 stops: the
// sweep in sample_data/, regenerated in-process with the same simulator settings), in points per
// second (items_per_second).
//
//   build/bin/bench_association --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>

#include "rigcal/core/voxel/association.h"
#include "rigcal/search/nearest_neighbors.h"
#include "rigcal/sim/simulator.h"

using namespace rigcal;

namespace {

struct SampleSweep {
  sim::SimulationResult sim;
  AssociationInput input;
  VoxelSettings settings;
  std::size_t points = 0;
};

// sample_data/README.md: rigcal simulate --rig car-roof-4 --scene room --mode stop-and-go
// --stops 24 --wobble-deg 2 --seed 2024.
const SampleSweep& sampleSweep() {
  static const SampleSweep sweep = [] {
    SampleSweep out;
    sim::SimulationSettings s;
    s.rig = sim::builtinRig("car-roof-4");
    s.scene.kind = sim::SceneKind::kRoom;
    s.sweep.stops = 24;
    s.sweep.wobble_deg = 2.0;
    s.seed = 2024;
    s.num_threads = 2;
    out.sim = sim::simulate(s);
    if (!out.sim.ok) {
      std::fprintf(stderr, "simulation failed: %s\n", out.sim.message.c_str());
      std::exit(1);
    }
    for (std::size_t j = 0; j < out.sim.keyframe_stamps_ns.size(); ++j)
      out.input.T_W_B.push_back(out.sim.T_W_B(out.sim.keyframe_stamps_ns[j]));
    for (std::size_t k = 0; k < out.sim.lidars.size(); ++k) {
      const sim::SimulatedLidar& l = out.sim.lidars[k];
      out.input.T_B_L.push_back(l.T_B_L);
      out.settings.noise_models.push_back(PointNoiseModel{l.range_sigma_m, l.angle_sigma_deg * M_PI / 180.0});
      for (std::size_t j = 0; j < l.scans.size(); ++j) {
        out.input.scans.push_back(ScanRef{static_cast<int>(j), static_cast<int>(k), &l.scans[j]});
        out.points += l.scans[j].size();
      }
    }
    return out;
  }();
  return sweep;
}

void reportFeatures(benchmark::State& state, const AssociationResult& r) {
  state.counters["features"] = static_cast<double>(r.features.size());
  state.counters["points_used"] = static_cast<double>(r.stats.points_used);
}

// A fresh association (grid built from scratch) with round `range(1)` of the default schedule.
void BM_AssociateFresh(benchmark::State& state) {
  const SampleSweep& sweep = sampleSweep();
  VoxelSettings s = sweep.settings.forRound(static_cast<std::size_t>(state.range(1)));
  s.num_threads = static_cast<int>(state.range(0));
  AssociationResult r;
  for (auto _ : state) {
    r = associateVoxels(sweep.input, s);
    benchmark::DoNotOptimize(r.features.data());
  }
  reportFeatures(state, r);
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(sweep.points));
}
BENCHMARK(BM_AssociateFresh)->ArgNames({"threads", "round"})->Args({1, 1})->Args({2, 1})->Args({1, 0})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

// Re-association between rounds after a state change below grid_reuse_tolerance_m: the grid is
// kept and only the cut runs.
void BM_AssociateReusedGrid(benchmark::State& state) {
  const SampleSweep& sweep = sampleSweep();
  VoxelSettings s = sweep.settings;
  s.num_threads = static_cast<int>(state.range(0));
  VoxelAssociator associator(s);
  associator.associate(sweep.input, 1);
  AssociationResult r;
  for (auto _ : state) {
    r = associator.associate(sweep.input, 1);
    benchmark::DoNotOptimize(r.features.data());
  }
  reportFeatures(state, r);
  state.counters["reinserted"] = r.stats.scans_reinserted;
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(sweep.points));
}
BENCHMARK(BM_AssociateReusedGrid)->ArgNames({"threads"})->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The baseline an ICP-based calibrator pays per iteration: a k-d tree (PCL KdTreeFLANN) over the
// same world points, and the 5 nearest neighbours of each point. Same points/s units, so the
// ratio to BM_AssociateFresh is read off items_per_second.
void BM_KdTreeBuildAndQuery5(benchmark::State& state) {
  const SampleSweep& sweep = sampleSweep();
  Eigen::Matrix3Xf world(3, static_cast<Eigen::Index>(sweep.points));
  Eigen::Index c = 0;
  for (const ScanRef& ref : sweep.input.scans) {
    const Eigen::Isometry3f G = (sweep.input.T_W_B[ref.keyframe] * sweep.input.T_B_L[ref.lidar]).cast<float>();
    for (Eigen::Index i = 0; i < ref.scan->points.cols(); ++i) world.col(c++) = G * ref.scan->points.col(i);
  }
  double checksum = 0.0;
  for (auto _ : state) {
    const NearestNeighbors tree(world);
    for (Eigen::Index i = 0; i < world.cols(); ++i)
      checksum += tree.knn(world.col(i).cast<double>(), 5).back().squared_distance;
    benchmark::DoNotOptimize(checksum);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(sweep.points));
}
BENCHMARK(BM_KdTreeBuildAndQuery5)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

}  // namespace

BENCHMARK_MAIN();

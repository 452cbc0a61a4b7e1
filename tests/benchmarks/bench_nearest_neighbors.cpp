// rigcal's k-d tree (rigcal/search/nearest_neighbors.h: FLANN's single k-d tree searched one query
// at a time) against the same queries through PCL's KdTreeFLANN::nearestKSearch, the tree it
// replaced (the same FLANN index behind FLANN's batch knnSearch, which opens an OpenMP region per
// call). Real data: the OpenCalib scene 0001 top lidar (Pandar64) as the tree, its left lidar
// placed by the shipped initial guess as the queries (as the static search's overlap fit asks).
// Run: build/bin/bench_nearest_neighbors (results in docs/benchmarks.md).
#include "rigcal/io/point_file.h"
#include "rigcal/search/nearest_neighbors.h"

#include <benchmark/benchmark.h>

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <filesystem>

namespace {

using namespace rigcal;

const std::string kScene = std::string(RIGCAL_SHARED_DATA_DIR) + "/opencalib-3lidar/0001/";

struct Clouds {
  Eigen::Matrix3Xf tree, queries;
  bool found = false;
};

const Clouds& clouds() {
  static const Clouds c = [] {
    Clouds out;
    if (!std::filesystem::exists(kScene + "top.pcd")) return out;
    ReadOptions o;
    o.min_range_m = 2.0;
    out.tree = readPointFile(kScene + "top.pcd", o).scan.points;
    // left.pcd through the scene's initial_extrinsic.txt guess (yaw 90 deg, t from the file).
    const Eigen::Matrix3Xf left = readPointFile(kScene + "left.pcd", o).scan.points;
    Eigen::Isometry3f X = Eigen::Isometry3f::Identity();
    X.linear() = Eigen::AngleAxisf(static_cast<float>(M_PI / 2), Eigen::Vector3f::UnitZ()).toRotationMatrix();
    X.translation() = Eigen::Vector3f(-0.0676f, 0.6258f, -0.3515f);
    out.queries = X * left;
    out.found = true;
    return out;
  }();
  return c;
}

bool skipWithoutData(benchmark::State& state) {
  if (clouds().found) return false;
  state.SkipWithError(("no " + kScene + "top.pcd").c_str());
  return true;
}

// k nearest (state.range(0)) through rigcal::NearestNeighbors.
void BM_Knn(benchmark::State& state) {
  if (skipWithoutData(state)) return;
  const NearestNeighbors tree(clouds().tree);
  const Eigen::Matrix3Xf& q = clouds().queries;
  const int k = static_cast<int>(state.range(0));
  double checksum = 0.0;
  for (auto _ : state)
    for (Eigen::Index i = 0; i < q.cols(); ++i) checksum += tree.knn(q.col(i).cast<double>(), k).back().squared_distance;
  benchmark::DoNotOptimize(checksum);
  state.SetItemsProcessed(state.iterations() * q.cols());
}
BENCHMARK(BM_Knn)->ArgName("k")->Arg(1)->Arg(5)->Arg(12)->Unit(benchmark::kMillisecond);

// The same through PCL's KdTreeFLANN (the baseline).
void BM_PclKdTreeFlannKnn(benchmark::State& state) {
  if (skipWithoutData(state)) return;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (Eigen::Index i = 0; i < clouds().tree.cols(); ++i)
    cloud->push_back(pcl::PointXYZ(clouds().tree(0, i), clouds().tree(1, i), clouds().tree(2, i)));
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(cloud);
  const Eigen::Matrix3Xf& q = clouds().queries;
  const int k = static_cast<int>(state.range(0));
  std::vector<int> idx(static_cast<std::size_t>(k));
  std::vector<float> d2(static_cast<std::size_t>(k));
  double checksum = 0.0;
  for (auto _ : state)
    for (Eigen::Index i = 0; i < q.cols(); ++i) {
      tree.nearestKSearch(pcl::PointXYZ(q(0, i), q(1, i), q(2, i)), k, idx, d2);
      checksum += d2.back();
    }
  benchmark::DoNotOptimize(checksum);
  state.SetItemsProcessed(state.iterations() * q.cols());
}
BENCHMARK(BM_PclKdTreeFlannKnn)->ArgName("k")->Arg(1)->Arg(5)->Arg(12)->Unit(benchmark::kMillisecond);

// The overlap fit's query: the nearest point within a gate (state.range(0) cm); before, the
// unbounded nearest (BM_Knn/k:1) checked against the gate afterwards.
void BM_NearestWithinGate(benchmark::State& state) {
  if (skipWithoutData(state)) return;
  const NearestNeighbors tree(clouds().tree);
  const Eigen::Matrix3Xf& q = clouds().queries;
  const double gate = 0.01 * static_cast<double>(state.range(0));
  std::int64_t found = 0;
  for (auto _ : state)
    for (Eigen::Index i = 0; i < q.cols(); ++i) found += tree.nearest(q.col(i).cast<double>(), gate).index >= 0;
  benchmark::DoNotOptimize(found);
  state.SetItemsProcessed(state.iterations() * q.cols());
}
BENCHMARK(BM_NearestWithinGate)->ArgName("gate_cm")->Arg(20)->Arg(100)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

// Read throughput of the bag readers against the sweep directory's PCD reader, on the same points:
//   python3 tests/fixtures/write_bags.py --bench DIR
//   build/bin/bench_bag_read DIR
// prints points per second (best of 3) for every bench bag and for DIR/pcd/lidar/*.pcd.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "rigcal/io/point_file.h"
#include "rigcal/io/bag/bag_scans.h"

namespace {

template <class F>
void row(const std::string& name, F read) {
  double best = 1e300;
  std::size_t points = 0;
  for (int rep = 0; rep < 3; ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    points = read();
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::printf("%-22s %10zu points  %8.3f s  %7.1f Mpoints/s\n", name.c_str(), points, best, points / best * 1e-6);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: bench_bag_read DIR (written by write_bags.py --bench DIR)\n");
    return 1;
  }
  namespace fs = std::filesystem;
  const std::string dir = argv[1];
  std::vector<std::string> pcds;
  for (const auto& e : fs::directory_iterator(dir + "/pcd/lidar")) pcds.push_back(e.path().string());
  std::sort(pcds.begin(), pcds.end());
  row("pcd (readPointFile)", [&] {
    std::size_t n = 0;
    for (const auto& p : pcds) n += rigcal::readPointFile(p).scan.size();
    return n;
  });
  for (const char* bag : {"bench_none.mcap", "bench_zstd.mcap", "bench_sqlite", "bench_lz4.bag"}) {
    row(bag, [&] {
      rigcal::bag::BagScanStream s({dir + "/" + bag}, {{"/ouster/points", {}}});
      std::size_t n = 0, lidar = 0;
      rigcal::Scan scan;
      while (s.next(lidar, scan)) n += scan.size();
      return n;
    });
  }
  return 0;
}

// Point file readers on the real files in ../shared/data (README there): OpenCalib binary_compressed
// PCDs, the HDL-32E binary PLY pair and the Stanford bunny ascii PLYs. Counts are compared with each
// file's own header, coordinates are checked by the alignment the data set ships (a reader that
// mixes up offsets, types or byte order cannot align them).
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <filesystem>
#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <unordered_set>

#include "rigcal/io/point_file.h"

using namespace rigcal;

namespace {

const std::string kData = RIGCAL_SHARED_DATA_DIR;

// The point count a header states on its line starting with `key` (e.g. "POINTS", "element vertex").
std::size_t headerCount(const std::string& path, const std::string& key) {
  std::ifstream in(path, std::ios::binary);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(key + " ", 0) == 0) return std::stoul(line.substr(key.size() + 1));
    if (line.rfind("DATA", 0) == 0 || line.rfind("end_header", 0) == 0) break;
  }
  return 0;
}

struct VoxelSet {
  double size;
  std::unordered_set<std::int64_t> cells;
  static std::int64_t key(const Eigen::Vector3d& p, double s, int dx = 0, int dy = 0, int dz = 0) {
    const auto c = [&](double v, int d) { return (static_cast<std::int64_t>(std::floor(v / s)) + d) & 0x1fffff; };
    return (c(p.x(), dx) << 42) | (c(p.y(), dy) << 21) | c(p.z(), dz);
  }
  void add(const Eigen::Vector3d& p) { cells.insert(key(p, size)); }
  bool near(const Eigen::Vector3d& p) const {
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz)
          if (cells.count(key(p, size, dx, dy, dz))) return true;
    return false;
  }
};

// Fraction of `source` points that land next to a `target` point after T_target_source.
double overlap(const Scan& target, const Scan& source, const Eigen::Isometry3d& T_target_source, double voxel) {
  VoxelSet set{voxel, {}};
  for (Eigen::Index i = 0; i < target.points.cols(); ++i) set.add(target.points.col(i).cast<double>());
  std::size_t hit = 0;
  for (Eigen::Index i = 0; i < source.points.cols(); ++i)
    hit += set.near(T_target_source * source.points.col(i).cast<double>());
  return double(hit) / double(source.points.cols());
}

}  // namespace

TEST(PointFileRealData, OpenCalibBinaryCompressed) {
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(kData + "/opencalib-3lidar")) {
    if (entry.path().extension() != ".pcd") continue;
    ++files;
    const std::string path = entry.path().string();
    const std::string scene = entry.path().parent_path().filename().string();
    const std::string lidar = entry.path().stem().string();
    {
      SCOPED_TRACE(path);
      const PointFileResult r = readPointFile(path);
      EXPECT_EQ(r.stats.format, "pcd-binary_compressed");
      EXPECT_EQ(r.stats.points_read, headerCount(path, "POINTS"));
      EXPECT_EQ(r.stats.time_field, "timestamp");
      EXPECT_TRUE(r.stats.has_intensity);
      EXPECT_EQ(r.stats.points_read,
                r.stats.points_kept + r.stats.dropped_nonfinite + r.stats.dropped_zero + r.stats.dropped_range);
      EXPECT_GT(r.stats.points_kept, r.stats.points_read / 2);
      // Absolute unix times: the stamp becomes the earliest point, a sweep lasts about 0.1 s.
      EXPECT_GT(r.scan.stamp_ns, 1'000'000'000LL * 1'000'000'000LL);
      const auto [lo, hi] = std::minmax_element(r.scan.time_s.begin(), r.scan.time_s.end());
      EXPECT_GE(*lo, 0.0f);
      EXPECT_GT(*hi, 0.02f);
      EXPECT_LT(*hi, 0.25f);
      EXPECT_TRUE(r.stats.warnings.empty());
      // Ranges of a car-mounted lidar in metres.
      const Eigen::VectorXf range = r.scan.points.colwise().norm();
      EXPECT_GT(range.maxCoeff(), 20.0f);
      EXPECT_LT(range.minCoeff(), 10.0f);
      std::printf("%s/%s: %zu points, %zu kept, %zu NaN/Inf, %zu zero, time span %.4f s\n", scene.c_str(),
                  lidar.c_str(),
                  r.stats.points_read, r.stats.points_kept, r.stats.dropped_nonfinite, r.stats.dropped_zero,
                  double(*hi - *lo));
    }
  }
  EXPECT_EQ(files, 9u);
}

TEST(PointFileRealData, Hdl32BinaryPlyAlignsWithShippedTransform) {
  const std::string dir = kData + "/hdl32-pair/";
  const PointFileResult target = readPointFile(dir + "target.ply");
  const PointFileResult source = readPointFile(dir + "source.ply");
  for (const auto* r : {&target, &source}) {
    EXPECT_EQ(r->stats.format, "ply-binary_little_endian");
    EXPECT_TRUE(r->stats.has_intensity);
  }
  EXPECT_EQ(source.stats.points_read, headerCount(dir + "source.ply", "element vertex"));
  EXPECT_EQ(target.stats.points_read, headerCount(dir + "target.ply", "element vertex"));
  Eigen::Matrix4d M;
  std::ifstream in(dir + "T_target_source.txt");
  for (int i = 0; i < 16; ++i) in >> M(i / 4, i % 4);
  ASSERT_TRUE(in);
  const Eigen::Isometry3d T(M);
  const double before = overlap(target.scan, source.scan, Eigen::Isometry3d::Identity(), 0.1);
  const double after = overlap(target.scan, source.scan, T, 0.1);
  std::printf("hdl32: overlap at 0.1 m voxels: identity %.3f, T_target_source %.3f\n", before, after);
  EXPECT_GT(after, before + 0.1);
  EXPECT_GT(after, 0.7);
}

TEST(PointFileRealData, BunnyAsciiPlyWithTrailingElement) {
  const std::string dir = kData + "/bunny/";
  std::map<std::string, Eigen::Isometry3d> pose;
  std::ifstream conf(dir + "bun.conf");
  for (std::string line; std::getline(conf, line);) {
    std::istringstream ls(line);
    std::string kind, name;
    double t[3], q[4];
    if (!(ls >> kind >> name) || kind != "bmesh") continue;
    ls >> t[0] >> t[1] >> t[2] >> q[0] >> q[1] >> q[2] >> q[3];
    // README: p = R(q)^T p_scan + t.
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix().transpose();
    T.translation() << t[0], t[1], t[2];
    pose[name] = T;
  }
  std::map<std::string, Scan> scans;
  for (const char* name : {"bun000.ply", "bun045.ply", "bun090.ply"}) {
    const std::string path = dir + name;
    const PointFileResult r = readPointFile(path);
    EXPECT_EQ(r.stats.format, "ply-ascii");
    EXPECT_EQ(r.stats.points_read, headerCount(path, "element vertex"));
    EXPECT_EQ(r.stats.points_kept, r.stats.points_read);
    // The first vertex equals the first body line, parsed here independently.
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line) && line.rfind("end_header", 0) != 0) {}
    std::getline(in, line);
    std::istringstream first(line);
    float x, y, z;
    first >> x >> y >> z;
    EXPECT_EQ(r.scan.points(0, 0), x);
    EXPECT_EQ(r.scan.points(1, 0), y);
    EXPECT_EQ(r.scan.points(2, 0), z);
    scans[name] = r.scan;
  }
  ASSERT_TRUE(pose.count("bun045.ply"));
  const Eigen::Isometry3d T_000_045 = pose["bun000.ply"].inverse() * pose["bun045.ply"];
  const double before = overlap(scans["bun000.ply"], scans["bun045.ply"], Eigen::Isometry3d::Identity(), 0.001);
  const double after = overlap(scans["bun000.ply"], scans["bun045.ply"], T_000_045, 0.001);
  std::printf("bunny 045 -> 000: overlap at 1 mm voxels: identity %.3f, bun.conf %.3f\n", before, after);
  EXPECT_GT(after, before + 0.1);
}

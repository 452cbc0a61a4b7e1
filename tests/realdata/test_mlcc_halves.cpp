// A real re-capture of an unchanged rig (issue 16): mlcc-scene2's 12 stops split into the even and
// the odd stops, calibrated as two captures from the config's start. Their extrinsics must agree
// within the reported uncertainty: the Mahalanobis distance of their difference under the sum of
// the two covariances <= sqrt(16.8) = 4.1 (6 dof, 99 %) for L0 and L2, with the covariance that
// applies between two captures of the same sensors (the reported one without the consider term,
// which the two share; docs/algorithms.md "Measured terms"). The point-noise term alone, what was
// reported before, is printed beside it.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>

#include "rigcal/core/se3.h"
#include "rigcal/io/results_io.h"
#include "support/cli.h"

using namespace rigcal;
namespace fs = std::filesystem;

namespace {
const fs::path kData = fs::path(RIGCAL_SHARED_DATA_DIR) / "mlcc-scene2";

// A capture of the stops with index % 2 == parity (in stamp order): symlinks, the same config.
fs::path half(const fs::path& work, int parity) {
  const fs::path dir = work / (parity ? "odd" : "even");
  std::set<std::pair<long long, std::string>> stops;
  for (const auto& e : fs::directory_iterator(kData / "L1"))
    stops.insert({std::stoll(e.path().stem().string()), e.path().filename().string()});
  int i = 0;
  for (const auto& [stamp, file] : stops) {
    if (i++ % 2 != parity) continue;
    for (const char* l : {"L0", "L1", "L2"}) {
      fs::create_directories(dir / l);
      fs::create_symlink(kData / l / file, dir / l / file);
    }
  }
  fs::create_symlink(kData / "poses.txt", dir / "poses.txt");
  fs::copy_file(kData / "config.yaml", dir / "config.yaml");
  return dir;
}

CalibrationResult calibrate(const fs::path& dir) {
  const std::string out = (dir / "out").string();
  const int rc = test::run("calibrate --config " + (dir / "config.yaml").string() + " --out " + out, out + ".log");
  EXPECT_TRUE(rc == 0 || rc == 3) << dir << ": exit " << rc;
  return io::readResults(out + "/results.yaml");
}
}  // namespace

TEST(MlccHalves, EvenAndOddStopsAgreeWithinTheReportedUncertainty) {
  if (!fs::exists(kData)) GTEST_SKIP() << kData << " not found";
  const fs::path work = fs::temp_directory_path() / ("rigcal_mlcc_halves_" + std::to_string(::getpid()));
  fs::remove_all(work);
  const CalibrationResult even = calibrate(half(work, 0)), odd = calibrate(half(work, 1));
  for (const char* name : {"L0", "L2"}) {
    const auto find = [&](const CalibrationResult& r) -> const LidarResult& {
      for (const auto& l : r.lidars)
        if (l.name == name) return l;
      throw std::runtime_error(std::string("no lidar ") + name);
    };
    const LidarResult &a = find(even), &b = find(odd);
    const Vec6 d = boxminus(a.T_base_lidar, b.T_base_lidar);
    const Mat6 S = a.covariance - a.covariance_consider + b.covariance - b.covariance_consider;
    const Mat6 S_point = a.covariance_point_noise + b.covariance_point_noise;
    const double D = std::sqrt(d.dot(S.ldlt().solve(d))), D_point = std::sqrt(d.dot(S_point.ldlt().solve(d)));
    std::cout << name << ": even vs odd " << rotationDistance(a.T_base_lidar, b.T_base_lidar) * 180 / M_PI << " deg / "
              << translationDistance(a.T_base_lidar, b.T_base_lidar) * 1000 << " mm; Mahalanobis distance " << D
              << " (point-noise term alone " << D_point << "); limited by " << a.limited_by << " / " << b.limited_by
              << "\n";
    EXPECT_LE(D, 4.1) << name;
  }
  fs::remove_all(work);
}

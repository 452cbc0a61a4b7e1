// A real re-capture of an unchanged rig: mlcc-scene2's 12 stops split into the even and
// the odd stops, calibrated as two captures from the config's start. `rigcal regress`'s comparison
// (compareLidar) of the two must not find a move by the sigma test: the Mahalanobis distance of
// their difference <= sqrt(16.8) = 4.1 (6 dof, 99 %) for L0 and L2, under the covariance that
// applies between two captures of the same sensors (the reported one without the consider term,
// which the two share; docs/reliability.md). And the whole capture's result lies within each
// half's 99 % ellipsoid. The point-noise term alone, what was reported before, is printed beside.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>

#include "rigcal/core/se3.h"
#include "rigcal/io/results_io.h"
#include "rigcal/pipeline/regress.h"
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

// Calibrates the capture in `dir` (its config.yaml) into `out` (default dir/out).
CalibrationResult calibrate(const fs::path& dir, fs::path out_dir = {}) {
  if (out_dir.empty()) out_dir = dir / "out";
  fs::create_directories(out_dir.parent_path());
  const std::string out = out_dir.string();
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
  const CalibrationResult whole = calibrate(kData, work / "whole");
  RegressSettings sigma_only;
  sigma_only.rot_tol_deg = sigma_only.trans_tol_m = 1e9;  // the sigma test alone
  sigma_only.sigma_k = 4.1;
  for (const char* name : {"L0", "L2"}) {
    const auto find = [&](const CalibrationResult& r) -> const LidarResult& {
      for (const auto& l : r.lidars)
        if (l.name == name) return l;
      throw std::runtime_error(std::string("no lidar ") + name);
    };
    const LidarResult &a = find(even), &b = find(odd), &w = find(whole);
    const LidarRegression r = compareLidar(a, b, sigma_only);
    std::cout << name << ": even vs odd " << r.rotation_deg << " deg / " << r.translation_m * 1000
              << " mm; Mahalanobis distance " << r.mahalanobis << " (point-noise term alone "
              << r.term_mahalanobis[0] << "); limited by " << a.limited_by << " / " << b.limited_by << "\n";
    EXPECT_FALSE(r.exceeds_sigma) << name << ": " << r.mahalanobis;
    EXPECT_LE(r.mahalanobis, 4.1) << name;
    for (const LidarResult* h : {&a, &b}) {
      const Vec6 d = boxminus(w.T_base_lidar, h->T_base_lidar);
      const Mat6 S = h->covariance - h->covariance_consider;
      const double m2 = d.dot(S.ldlt().solve(d));
      std::cout << name << ": whole capture against the " << (h == &a ? "even" : "odd") << " half: Mahalanobis^2 "
                << m2 << " (99 %: 16.8)\n";
      EXPECT_LE(m2, 16.8) << name;
    }
  }
  fs::remove_all(work);
}

// ICP on real scans from ../shared/data: the Stanford bunny (bun045 -> bun000, reference bun.conf)
// and a Velodyne HDL-32E pair (reference T_target_source.txt).
#include "rigcal/io/point_file.h"
#include "rigcal/pipeline/icp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

namespace rigcal {
namespace {

const std::string kData = RIGCAL_SHARED_DATA_DIR;

/// bun.conf line "bmesh <file> tx ty tz qx qy qz qw": p_common = R(q)^T p_scan + t (data README).
SE3 bunnyPose(const std::string& file) {
  std::ifstream in(kData + "/bunny/bun.conf");
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string tag, name;
    double tx, ty, tz, qx, qy, qz, qw;
    if (ss >> tag >> name >> tx >> ty >> tz >> qx >> qy >> qz >> qw && tag == "bmesh" && name == file) {
      const Eigen::Quaterniond q(qw, qx, qy, qz);
      return makeSE3(q.normalized().toRotationMatrix().transpose(), Vec3(tx, ty, tz));
    }
  }
  ADD_FAILURE() << "no " << file << " in bun.conf";
  return SE3::Identity();
}

TEST(IcpRealdata, BunnyFs3rRecoversBunConfFrom10DegAnd10mm) {
  const Scan target = readPointFile(kData + "/bunny/bun000.ply").scan;
  const Scan source = readPointFile(kData + "/bunny/bun045.ply").scan;
  ASSERT_GT(target.size(), 30000u);
  ASSERT_GT(source.size(), 30000u);
  // bun000 is the common frame (identity), so T_000_045 = pose of bun045.
  const SE3 T_ref = bunnyPose("bun000.ply").inverse() * bunnyPose("bun045.ply");

  IcpSettings s;
  s.method = IcpMethod::kPointToPointFs3r;
  s.kernel = IcpRobustKernel::kHuber;
  s.max_correspondence_distance_m = 0.02;  // bunny is ~0.15 m across, scanner noise ~0.1 mm
  s.gate_rmse_factor = 3.0;
  s.min_correspondence_distance_m = 0.002;
  s.huber_delta_m = 0.001;
  s.max_iterations = 200;
  s.source_voxel_m = 0.0015;  // ~40k -> ~10k source points; the target keeps every point
  const IcpTarget tree(target.points, false);

  // Perturbations of 10 deg about several axes and 10 mm along several directions, on the left.
  const Vec3 axes[] = {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(1, 1, 1).normalized(),
                       Vec3(-1, 1, 0).normalized(), Vec3(0, -1, 1).normalized()};
  int k = 0;
  for (const Vec3& axis : axes) {
    const Vec3 dir = axes[(k + 2) % 6];
    Vec6 d;
    d << axis * (10.0 * M_PI / 180.0), dir * 0.010;
    const SE3 T_init = boxplus(T_ref, d);
    const IcpResult r = icp(source.points, tree, T_init, s);
    const double rot_deg = rotationDistance(r.T_target_source, T_ref) * 180.0 / M_PI;
    const double trans_mm = translationDistance(r.T_target_source, T_ref) * 1e3;
    std::printf("bunny start %d: %s after %d it, %zu inliers, rmse %.3f mm, error %.3f deg / %.3f mm\n", k,
                toString(r.status), r.iterations, r.inliers, r.rmse_m * 1e3, rot_deg, trans_mm);
    EXPECT_LT(rot_deg, 0.3) << "start " << k;
    EXPECT_LT(trans_mm, 1.0) << "start " << k;
    ++k;
  }
}

SE3 readMatrix4(const std::string& path) {
  std::ifstream in(path);
  Mat4 M;
  for (int i = 0; i < 16; ++i) in >> M(i / 4, i % 4);
  EXPECT_TRUE(static_cast<bool>(in)) << path;
  SE3 T = SE3::Identity();
  T.matrix() = M;
  return T;
}

TEST(IcpRealdata, Hdl32PairFromIdentityToReference) {
  const Scan target = readPointFile(kData + "/hdl32-pair/target.ply").scan;
  const Scan source = readPointFile(kData + "/hdl32-pair/source.ply").scan;
  const SE3 T_ref = readMatrix4(kData + "/hdl32-pair/T_target_source.txt");
  for (IcpMethod method : {IcpMethod::kPointToPlane, IcpMethod::kPointToPointFs3r}) {
    IcpSettings s;
    s.method = method;
    s.kernel = IcpRobustKernel::kHuber;
    s.source_voxel_m = 0.1;
    s.max_correspondence_distance_m = 2.0;
    s.gate_rmse_factor = 3.0;
    s.min_correspondence_distance_m = 0.3;
    s.huber_delta_m = 0.1;
    s.max_iterations = 100;
    const IcpResult r = icp(source.points, target.points, SE3::Identity(), s);
    const double rot_deg = rotationDistance(r.T_target_source, T_ref) * 180.0 / M_PI;
    const double trans_cm = translationDistance(r.T_target_source, T_ref) * 100.0;
    std::printf("hdl32 %s: %s after %d it, %zu inliers, rmse %.3f m, error %.3f deg / %.2f cm\n",
                method == IcpMethod::kPointToPlane ? "point-to-plane" : "point-to-point FS3R",
                toString(r.status), r.iterations, r.inliers, r.rmse_m, rot_deg, trans_cm);
    EXPECT_LT(rot_deg, 0.3);
    EXPECT_LT(trans_cm, 3.0);
  }
}

}  // namespace
}  // namespace rigcal

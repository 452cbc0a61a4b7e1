// Map quality (pipeline/map_quality.h) on hand-made captures with known answers, and the reader of
// `--reference` files (io/reference_extrinsics.h).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "rigcal/core/error.h"
#include "rigcal/io/reference_extrinsics.h"
#include "rigcal/pipeline/map_quality.h"

using namespace rigcal;

namespace {

// A grid of points on z = z0 over [0, 2) x [0, 2) m, step 2 cm (offset by 1 cm so none lies on a
// cell border), in the lidar frame.
Scan planeScan(double z0) {
  Scan s;
  const int n = 100;
  s.points.resize(3, n * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      s.points.col(i * n + j) = Eigen::Vector3f(0.01f + 0.02f * i, 0.01f + 0.02f * j, static_cast<float>(z0));
  return s;
}

// Two lidars, one keyframe, both seeing the plane z = 0.05 m of the world; lidar 1 as given.
KeyframedCapture twoLidarPlane() {
  KeyframedCapture cap;
  cap.keyframe_stamps_ns = {0};
  cap.T_W_B = {SE3::Identity()};
  for (const char* name : {"a", "b"}) {
    KeyframedLidar l;
    l.name = name;
    l.scans.push_back(planeScan(0.05));
    l.keyframe.push_back(0);
    cap.lidars.push_back(l);
  }
  return cap;
}

SE3 shiftZ(double dz) { return makeSE3(Mat3::Identity(), Vec3(0, 0, dz)); }

}  // namespace

TEST(MapQuality, AlignedLidarsGiveThinPlanesAndOneLayerOfCells) {
  const KeyframedCapture cap = twoLidarPlane();
  const MapQuality q = mapQuality(cap, cap.T_W_B, {SE3::Identity(), SE3::Identity()}, {}, "result");
  EXPECT_EQ(q.extrinsics, "result");
  EXPECT_EQ(q.planes, 16);  // 2 x 2 m in 0.5 m cubes
  EXPECT_LT(q.median_thickness_m, 1e-6);
  EXPECT_EQ(q.occupied_cells, 400);  // 2 x 2 m in 0.1 m cells, one layer
}

// Two equal layers 2 cm apart: every point 1 cm from the mid-plane.
TEST(MapQuality, ALidarTwoCentimetresOffThickensEverySharedPlaneToOne) {
  const KeyframedCapture cap = twoLidarPlane();
  const MapQuality q = mapQuality(cap, cap.T_W_B, {SE3::Identity(), shiftZ(0.02)}, {}, "x");
  EXPECT_EQ(q.planes, 16);
  EXPECT_NEAR(q.median_thickness_m, 0.01, 1e-6);
  EXPECT_NEAR(q.rms_thickness_m, 0.01, 1e-6);
  EXPECT_EQ(q.occupied_cells, 400) << "still in the same layer of cells";
  // Moved into the next layer of cells: a ghost wall doubles the cells.
  EXPECT_EQ(mapQuality(cap, cap.T_W_B, {SE3::Identity(), shiftZ(0.1)}, {}, "x").occupied_cells, 800);
}

TEST(MapQuality, APlaneOneLidarSeesIsNotShared) {
  KeyframedCapture cap = twoLidarPlane();
  cap.lidars[1].scans[0].points.resize(3, 5);  // too few points for lidar b to count
  cap.lidars[1].scans[0].points.setZero();
  const MapQualitySettings s;
  const MapQuality q = mapQuality(cap, cap.T_W_B, {SE3::Identity(), SE3::Identity()}, s, "x");
  EXPECT_EQ(q.planes, 0);
  EXPECT_EQ(q.median_thickness_m, 0.0);
}

TEST(MapQuality, TheKeyframePoseIsApplied) {
  KeyframedCapture cap = twoLidarPlane();
  cap.lidars[1].scans[0] = planeScan(0.15);       // lidar b's points 10 cm higher...
  cap.keyframe_stamps_ns = {0, 1};
  cap.T_W_B = {SE3::Identity(), shiftZ(-0.10)};   // ...at a keyframe 10 cm lower
  cap.lidars[1].keyframe[0] = 1;
  const MapQuality q = mapQuality(cap, cap.T_W_B, {SE3::Identity(), SE3::Identity()}, {}, "x");
  EXPECT_EQ(q.occupied_cells, 400);
  EXPECT_LT(q.median_thickness_m, 1e-6);
}

TEST(ReferenceExtrinsics, ReadsMatricesAndTranslationRpy) {
  const auto path = std::filesystem::temp_directory_path() / "rigcal_reference_test.yaml";
  {
    std::ofstream f(path);
    f << "base_lidar: top\nnote: ignored\nlidars:\n"
         "  top: {T_base_lidar: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}\n"
         "  left:\n    T_base_lidar: [[0, -1, 0, 0.5], [1, 0, 0, 0.25], [0, 0, 1, -0.1], [0, 0, 0, 1]]\n"
         "    translation_m: [9, 9, 9]\n"  // the matrix wins
         "  right: {translation_m: [0.1, -0.5, 0.2], rpy_deg: [0, 0, -90]}\n";
  }
  const io::ReferenceExtrinsics r = io::readReferenceExtrinsics(path.string());
  EXPECT_EQ(r.base_lidar, "top");
  ASSERT_EQ(r.T_base_lidar.size(), 3u);
  EXPECT_LT((r.T_base_lidar.at("left").translation() - Vec3(0.5, 0.25, -0.1)).norm(), 1e-12);
  EXPECT_NEAR(rpyFromRotation(r.T_base_lidar.at("left").rotation()).z(), M_PI / 2, 1e-12);
  EXPECT_LT((r.T_base_lidar.at("right").translation() - Vec3(0.1, -0.5, 0.2)).norm(), 1e-12);
  EXPECT_NEAR(rpyFromRotation(r.T_base_lidar.at("right").rotation()).z(), -M_PI / 2, 1e-12);
  std::filesystem::remove(path);
}

TEST(ReferenceExtrinsics, ALidarWithoutAnExtrinsicIsADataErrorNamingIt) {
  const auto path = std::filesystem::temp_directory_path() / "rigcal_reference_bad.yaml";
  {
    std::ofstream f(path);
    f << "lidars:\n  left: {rpy_deg: [0, 0, 0]}\n";
  }
  try {
    io::readReferenceExtrinsics(path.string());
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kData);
    EXPECT_NE(std::string(e.what()).find("lidars.left"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

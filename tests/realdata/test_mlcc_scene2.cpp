// The real rotation sweep mlcc-scene2 (Livox MID-100: three MID-40 units, base L1 in the middle,
// 12 stop-and-go stops with gaps of 131 and 39 deg, wider than the base's 38 deg cone) from its
// config's start (the source project's documented guess, 1-2 deg / 0.35 m off), through the rigcal
// binary with --reference mlcc_result.yaml:
// - it converges: status ok, or degenerate with the reason in the warnings (never not_converged);
// - the trajectory does not split across the gaps: every stop within 5 cm / 2 deg of the source
//   project's refined poses (mlcc_poses.txt, after aligning the first stop);
// - on the result's poses the shared-plane thickness and the occupied 0.1 m cells are below the
//   factory calibration's and at most the source project's result's (factory.yaml,
//   mlcc_result.yaml), all printed with mlcc's result on its own poses.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>

#include "rigcal/io/config.h"
#include "rigcal/io/load_capture.h"
#include "rigcal/io/reference_extrinsics.h"
#include "rigcal/io/results_io.h"
#include "rigcal/io/tum_poses.h"
#include "rigcal/pipeline/capture.h"
#include "rigcal/pipeline/map_quality.h"
#include "support/cli.h"

using namespace rigcal;
namespace fs = std::filesystem;

namespace {

const fs::path kData = fs::path(RIGCAL_SHARED_DATA_DIR) / "mlcc-scene2";

std::vector<SE3> extrinsicsOf(const KeyframedCapture& cap, const io::ReferenceExtrinsics& ref) {
  std::vector<SE3> T;
  for (const auto& l : cap.lidars) {
    const auto it = ref.T_base_lidar.find(l.name);
    T.push_back(it == ref.T_base_lidar.end() ? SE3::Identity() : it->second);
  }
  return T;
}

void print(const char* what, const MapQuality& q) {
  std::printf("  %-40s shared planes %5d  median %6.2f mm  RMS %6.2f mm  occupied cells %d\n", what, q.planes,
              1e3 * q.median_thickness_m, 1e3 * q.rms_thickness_m, static_cast<int>(q.occupied_cells));
}

}  // namespace

TEST(MlccScene2, FromTheConfigsStartTheTrajectoryHoldsAndTheMapIsCrisperThanTheFactorys) {
  ASSERT_TRUE(fs::exists(kData / "config.yaml")) << kData;
  test::TempDir tmp("rigcal_mlcc_scene2");
  const fs::path out = tmp.path / "out";
  const auto t0 = std::chrono::steady_clock::now();
  const int code = test::run("calibrate --config " + (kData / "config.yaml").string() + " --out " + out.string() +
                                 " --reference " + (kData / "mlcc_result.yaml").string(),
                             (tmp.path / "log.txt").string());
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("rigcal calibrate: exit %d, %.1f s end to end\n", code, seconds);
  ASSERT_TRUE(fs::exists(out / "results.yaml")) << test::slurp((tmp.path / "log.txt").string());
  const CalibrationResult r = io::readResults((out / "results.yaml").string());
  for (const auto& w : r.warnings) std::printf("  warning: %s\n", w.c_str());

  // Converged; degenerate only with its reason.
  ASSERT_NE(r.status, CalibrationStatus::kNotConverged);
  if (r.status == CalibrationStatus::kOk) EXPECT_EQ(code, 0);
  else EXPECT_FALSE(r.warnings.empty()) << "degenerate without a reason";

  // Every stop within 5 cm / 2 deg of the source project's refined poses, first stop aligned.
  const std::vector<StampedPose> ref = readTumPoses((kData / "mlcc_poses.txt").string());
  ASSERT_EQ(ref.size(), r.T_W_B.size());
  ASSERT_EQ(r.keyframe_stamps_ns.front(), ref.front().stamp_ns);
  const SE3 align = ref.front().T_W_B * r.T_W_B.front().inverse();
  for (std::size_t j = 0; j < ref.size(); ++j) {
    ASSERT_EQ(r.keyframe_stamps_ns[j], ref[j].stamp_ns);
    const SE3 T = align * r.T_W_B[j];
    const double dt = translationDistance(T, ref[j].T_W_B), dr = rotationDistance(T, ref[j].T_W_B) * 180.0 / M_PI;
    std::printf("  stop %5.1f s: %5.2f cm %5.2f deg from mlcc_poses.txt\n", 1e-9 * static_cast<double>(ref[j].stamp_ns),
                100.0 * dt, dr);
    EXPECT_LT(dt, 0.05) << "stop " << j;
    EXPECT_LT(dr, 2.0) << "stop " << j;
  }

  // The map section: result, initial and the reference (mlcc_result.yaml) on the result's poses.
  ASSERT_EQ(r.map.entries.size(), 3u);
  const MapQuality& result = r.map.entries[0];
  const MapQuality& with_mlcc = r.map.entries[2];
  ASSERT_EQ(result.extrinsics, "result");
  ASSERT_EQ(with_mlcc.extrinsics, "reference");

  // The factory calibration on the same poses, and mlcc's result on its own poses, in process.
  const Config config = loadConfig((kData / "config.yaml").string());
  const KeyframedCapture cap = keyframeCapture(io::loadCapture(config), io::calibrateSettings(config));
  ASSERT_EQ(cap.keyframe_stamps_ns, r.keyframe_stamps_ns);
  const MapQualitySettings ms;
  const MapQuality factory =
      mapQuality(cap, r.T_W_B, extrinsicsOf(cap, io::readReferenceExtrinsics((kData / "factory.yaml").string())), ms,
                 "factory");
  std::vector<SE3> mlcc_poses;
  for (const auto& p : ref) mlcc_poses.push_back(p.T_W_B);
  const std::vector<SE3> mlcc_extrinsics =
      extrinsicsOf(cap, io::readReferenceExtrinsics((kData / "mlcc_result.yaml").string()));
  const MapQuality mlcc_own = mapQuality(cap, mlcc_poses, mlcc_extrinsics, ms, "mlcc");
  // The binary's reference entry is the same computation (the poses read back from poses.txt,
  // 9 decimals, move a median by about 1e-9 m).
  const MapQuality mlcc_here = mapQuality(cap, r.T_W_B, mlcc_extrinsics, ms, "mlcc");
  EXPECT_EQ(mlcc_here.occupied_cells, with_mlcc.occupied_cells);
  EXPECT_NEAR(mlcc_here.median_thickness_m, with_mlcc.median_thickness_m, 1e-7);

  std::printf("map quality (0.5 m planar cubes seen by two or more lidars; 0.1 m cells):\n");
  print("rigcal (result poses, result extrinsics)", result);
  print("factory.yaml on the result poses", factory);
  print("mlcc_result.yaml on the result poses", with_mlcc);
  print("initial extrinsics on the result poses", r.map.entries[1]);
  print("mlcc_result.yaml on mlcc_poses.txt", mlcc_own);

  EXPECT_LT(result.median_thickness_m, factory.median_thickness_m);
  EXPECT_LE(result.median_thickness_m, with_mlcc.median_thickness_m);
  EXPECT_LT(result.occupied_cells, factory.occupied_cells);
  EXPECT_LE(result.occupied_cells, with_mlcc.occupied_cells);
  // Against mlcc's own map (its poses and extrinsics, refined jointly on the full-resolution
  // points) the cell count is printed, not bounded: rigcal's map on its own poses has about 0.4 %
  // more cells there (a split trajectory: about 5 % more, and the pose bound above fails).
}

// Simulated scans written by io::writeSweepPcd come back unchanged through the ingest reader
// (io/point_file.h), per-point time and plane_id labels included.
#include <gtest/gtest.h>

#include <filesystem>

#include "rigcal/io/point_file.h"
#include "rigcal/io/point_file_write.h"
#include "rigcal/sim/simulator.h"

using namespace rigcal;

TEST(SimPcd, IngestReadsWhatTheSimulatorWrites) {
  sim::SimulationSettings s;
  s.rig = sim::builtinRig("car-roof-4");
  s.sweep.mode = sim::SweepMode::kContinuous;
  s.sweep.sweep_angle_deg = 6.0;  // 0.3 s: two or three scans per lidar, with per-point time
  const sim::SimulationResult r = sim::simulate(s);
  ASSERT_TRUE(r.ok) << r.message;
  for (const sim::SimulatedLidar& l : r.lidars) {
    const Scan& scan = l.scans.at(1);
    const std::string path = testing::TempDir() + "/sim_pcd_" + l.name + ".pcd";
    std::string error;
    ASSERT_TRUE(io::writeSweepPcd(path, scan, &error)) << error;
    ReadOptions options;
    options.stamp_ns = scan.stamp_ns;
    options.time_reference = TimeReference::kRelative;
    const PointFileResult back = readPointFile(path, options);
    EXPECT_EQ(back.stats.format, "pcd-binary");
    EXPECT_EQ(back.stats.time_field, "t");
    EXPECT_TRUE(back.stats.has_labels);
    ASSERT_EQ(back.scan.size(), scan.size()) << l.name;
    EXPECT_TRUE(back.scan.points == scan.points) << l.name;
    EXPECT_EQ(back.scan.intensity, scan.intensity);
    EXPECT_EQ(back.scan.time_s, scan.time_s);
    EXPECT_EQ(back.scan.label, scan.label);
    EXPECT_GT(scan.time_s.back(), 0.05f);
    std::filesystem::remove(path);
  }
}

TEST(SimPcd, UnwritablePathIsReported) {
  Scan scan;
  std::string error;
  EXPECT_FALSE(io::writeSweepPcd("/nonexistent-dir/x.pcd", scan, &error));
  EXPECT_NE(error.find("/nonexistent-dir/x.pcd"), std::string::npos);
}

// A synthetic CalibrationResult and merged clouds for the output tests (results, integration,
// report): three lidars with awkward names (one a YAML boolean word, one with a space), random
// extrinsics and SPD covariances, pairs, history, co-visibility, per-feature thickness, warnings and
// a config echo with characters that need quoting; clouds of a box room seen by every lidar, the
// "before" cloud with lidar 1 and 2 misaligned by known offsets.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "rigcal/core/calibration_result.h"
#include "rigcal/core/se3.h"
#include "rigcal/io/merged_cloud.h"

namespace rigcal::test {

inline Mat6 randomSpd(std::mt19937& rng, double scale) {
  std::normal_distribution<double> n(0.0, 1.0);
  Mat6 A;
  for (int i = 0; i < 36; ++i) A(i / 6, i % 6) = n(rng);
  return scale * scale * (A * A.transpose() / 6.0 + 0.1 * Mat6::Identity());
}

inline SE3 randomPose(std::mt19937& rng, double angle_rad, double translation_m) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vec6 xi;
  for (int i = 0; i < 3; ++i) xi(i) = angle_rad * n(rng);
  for (int i = 3; i < 6; ++i) xi(i) = translation_m * n(rng);
  return expSE3(xi);
}

inline CalibrationResult syntheticResult(unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  CalibrationResult r;
  r.status = CalibrationStatus::kOk;
  r.base_lidar = "top";
  const char* names[] = {"top", "yes", "rear left"};
  for (int k = 0; k < 3; ++k) {
    LidarResult l;
    l.name = names[k];
    if (k > 0) {
      l.T_base_lidar = randomPose(rng, 1.5, 0.8);
      l.T_base_lidar_initial = boxplus(l.T_base_lidar, Vec6(0.02, -0.01, 0.03, 0.05, -0.02, 0.01));
      l.covariance = randomSpd(rng, 1e-3);
      l.covariance_laplace = randomSpd(rng, 1.2e-3);
      l.covariance_point_noise = randomSpd(rng, 0.9e-3);
      l.covariance_jackknife = randomSpd(rng, 0.5e-3);
      l.covariance_association = randomSpd(rng, 0.7e-3);
      l.covariance_consider = randomSpd(rng, 0.3e-3);
      l.limited_by = k == 1 ? "association" : "sensor intrinsics";
    }
    l.observability.weakest_direction = Vec6(0.1, 0.0, 0.0, 0.2, 0.1, 0.97).normalized();
    l.observability.weakest_stddev = 0.004 + 0.001 * k;
    l.observability.weakest_is_rotation = false;
    l.observability.ok = k != 2;
    if (k == 1) l.observability.description = "translation along z of lidar yes is constrained to +-5 mm";
    l.residual_rms_m_before = 0.03 + 0.01 * u(rng);
    l.residual_rms_m = 0.004 + 0.001 * u(rng);
    l.noise_sigma_m = 0.003;
    l.noise_estimated = k == 2;
    l.features = 300 + 17 * k;
    l.points = 1234567 + k;
    l.scans = 24;
    r.lidars.push_back(l);
  }
  for (int a = 0; a < 3; ++a) {
    for (int b = a + 1; b < 3; ++b) {
      LidarPairResult p;
      p.a = r.lidars[a].name;
      p.b = r.lidars[b].name;
      p.T_a_b = r.lidars[a].T_base_lidar.inverse() * r.lidars[b].T_base_lidar;
      p.covariance = randomSpd(rng, 1.5e-3);
      p.shared_features = 100 + 10 * a + b;
      r.pairs.push_back(p);
    }
  }
  for (int j = 0; j < 5; ++j) {
    r.keyframe_stamps_ns.push_back(1700000000123456789LL + 500000000LL * j);
    r.T_W_B.push_back(j == 0 ? SE3::Identity() : randomPose(rng, 0.5, 2.0));
  }
  r.map_thickness_m_before = 0.0312;
  r.map_thickness_m_after = 0.0041;
  r.cost_initial = 1234.5;
  r.cost_final = 12.25;
  r.iterations = 9;
  r.runtime = {{"ingest", 1.25}, {"association", 0.5}, {"joint", 3.0}};
  r.history = {{"round 1 / poses", {1234.5, 400.0, 90.0}, 3, "step small"},
               {"round 1 / joint", {90.0, 20.0, 13.0, 12.5, 12.3, 12.25}, 6, "relative cost change"}};
  r.warnings = {"lidar \"rear left\": weakest direction exceeds the limit: 12 mm > 10 mm", "a second: warning"};
  r.covisibility.resize(3, 3);
  r.covisibility << 300, 120, 80, 120, 317, 60, 80, 60, 334;
  for (int i = 0; i < 200; ++i) {
    r.thickness_before_m.push_back(0.01 + 0.04 * u(rng));
    r.thickness_after_m.push_back(0.002 + 0.004 * u(rng));
  }
  r.config_echo = {{"base_lidar", "top"}, {"data", "sweep dir/with: colon"}, {"solver.max_iterations", "30"}};
  return r;
}

/// Points of a 10 x 8 x 3 m box room (floor, ceiling, walls) sampled per lidar, in W, with 2 mm
/// noise; in `before`, lidar k's points are displaced by misalignment(k) (lidar 0 is the reference).
inline SE3 misalignment(int k) {
  return k == 0 ? SE3::Identity() : expSE3(Vec6(0.0, 0.0, 0.01 * k, 0.0, 0.0, 0.03 * k));
}

inline void syntheticClouds(MergedClouds* before, MergedClouds* after, int points_per_lidar = 12000) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::normal_distribution<float> noise(0.0f, 0.002f);
  for (MergedClouds* c : {before, after}) {
    *c = MergedClouds();
    c->lidar_names = {"top", "yes", "rear left"};
  }
  for (int k = 0; k < 3; ++k) {
    Eigen::Matrix3Xf p(3, points_per_lidar);
    std::vector<float> intensity;
    for (int i = 0; i < points_per_lidar; ++i) {
      const int face = i % 4;
      const float a = u(rng), b = u(rng);
      Eigen::Vector3f q;
      if (face == 0) q = {10 * a, 8 * b, 0};        // floor
      else if (face == 1) q = {10 * a, 8 * b, 3};   // ceiling
      else if (face == 2) q = {0, 8 * a, 3 * b};    // wall x = 0
      else q = {10 * a, 8, 3 * b};                  // wall y = 8
      p.col(i) = q + Eigen::Vector3f(noise(rng), noise(rng), noise(rng));
      intensity.push_back(static_cast<float>(i % 256));
    }
    after->append(p, k, intensity);
    const SE3 M = misalignment(k);
    const Eigen::Matrix3Xf moved = (M.rotation().cast<float>() * p).colwise() + M.translation().cast<float>();
    before->append(moved, k, intensity);
  }
}

inline std::string readFile(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

inline std::filesystem::path freshDir(const std::string& name) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() / ("rigcal_out_test_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace rigcal::test

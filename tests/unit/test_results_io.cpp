// results.yaml / results.json / poses.txt (io/results_io.h): the DESIGN.md keys exactly, values that
// agree with the result (4x4, translation, quaternion, rpy, covariance, 1-sigma), YAML and JSON
// trees identical, and write -> readResults -> the same CalibrationResult bit for bit.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

#include "rigcal/core/error.h"
#include "rigcal/io/results_io.h"
#include "rigcal/io/tum_poses.h"
#include "test_results_io_fixture.h"

namespace fs = std::filesystem;
using namespace rigcal;

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

std::vector<std::string> keysOf(const YAML::Node& map) {
  std::vector<std::string> keys;
  for (const auto& kv : map) keys.push_back(kv.first.as<std::string>());
  return keys;
}

Eigen::MatrixXd matrixOf(const YAML::Node& rows) {
  Eigen::MatrixXd m(rows.size(), rows[0].size());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    for (std::size_t c = 0; c < rows[r].size(); ++c) m(r, c) = rows[r][c].as<double>();
  }
  return m;
}

Eigen::VectorXd vectorOf(const YAML::Node& list) {
  Eigen::VectorXd v(list.size());
  for (std::size_t i = 0; i < list.size(); ++i) v(i) = list[i].as<double>();
  return v;
}

// Every leaf of the YAML tree equals the JSON leaf at the same path (numbers exactly; null = NaN).
void expectSameTree(const YAML::Node& y, const nlohmann::json& j, const std::string& path) {
  if (y.IsMap()) {
    ASSERT_TRUE(j.is_object()) << path;
    ASSERT_EQ(y.size(), j.size()) << path;
    for (const auto& kv : y) {
      const std::string key = kv.first.as<std::string>();
      ASSERT_TRUE(j.contains(key)) << path << "." << key;
      expectSameTree(kv.second, j.at(key), path + "." + key);
    }
  } else if (y.IsSequence()) {
    ASSERT_TRUE(j.is_array()) << path;
    ASSERT_EQ(y.size(), j.size()) << path;
    for (std::size_t i = 0; i < y.size(); ++i) expectSameTree(y[i], j[i], path + "[" + std::to_string(i) + "]");
  } else if (j.is_string()) {
    EXPECT_EQ(y.as<std::string>(), j.get<std::string>()) << path;
  } else if (j.is_boolean()) {
    EXPECT_EQ(y.as<bool>(), j.get<bool>()) << path;
  } else if (j.is_null()) {
    EXPECT_TRUE(std::isnan(y.as<double>())) << path;
  } else {
    EXPECT_EQ(y.as<double>(), j.get<double>()) << path;
  }
}

void expectSameTransform(const SE3& a, const SE3& b) { EXPECT_EQ(a.matrix(), b.matrix()); }

}  // namespace

TEST(ResultsIo, YamlHasExactlyTheDesignKeysWithValuesOfTheResult) {
  const CalibrationResult r = test::syntheticResult();
  const fs::path dir = test::freshDir("keys");
  const std::vector<std::string> written = io::writeResultFiles(r, dir.string());
  ASSERT_EQ(written.size(), 3u);
  const YAML::Node y = YAML::LoadFile((dir / "results.yaml").string());

  // Top level: DESIGN.md's keys in its order, then rigcal's documented additions.
  EXPECT_EQ(keysOf(y), (std::vector<std::string>{"rigcal_version", "status", "base_lidar", "frame_convention",
                                                 "covariance_convention", "lidars", "pairs_convention", "pairs",
                                                 "quality", "details"}));
  EXPECT_EQ(y["rigcal_version"].as<std::string>(), r.rigcal_version);
  EXPECT_EQ(y["status"].as<std::string>(), "ok");
  EXPECT_EQ(y["base_lidar"].as<std::string>(), "top");
  // The convention strings of DESIGN.md, verbatim.
  EXPECT_EQ(y["frame_convention"].as<std::string>(),
            "T_base_lidar maps points from the lidar frame into the base lidar frame");
  EXPECT_EQ(y["covariance_convention"].as<std::string>(),
            "6x6 of d = [rx ry rz tx ty tz] (rad, m) with T_true = T_est [+] d, [+] = (Exp(d_r) R, Exp(d_r) t + "
            "d_t), in the base frame");

  ASSERT_EQ(keysOf(y["lidars"]), (std::vector<std::string>{"top", "yes", "rear left"}));
  for (const LidarResult& l : r.lidars) {
    const YAML::Node n = y["lidars"][l.name];
    const std::vector<std::string> keys = keysOf(n);
    const std::vector<std::string> design = {"T_base_lidar", "stddev_rotation_deg", "translation_m",
                                             "quaternion_xyzw", "rpy_deg", "covariance", "stddev_translation_m",
                                             "observability", "residual_rms_m", "features"};
    for (const std::string& k : design) EXPECT_NE(std::find(keys.begin(), keys.end(), k), keys.end()) << k;
    EXPECT_EQ(std::vector<std::string>(keys.begin(), keys.begin() + 10),
              (std::vector<std::string>{"T_base_lidar", "translation_m", "quaternion_xyzw", "rpy_deg", "covariance",
                                        "stddev_rotation_deg", "stddev_translation_m", "observability",
                                        "residual_rms_m", "features"}));
    EXPECT_EQ(std::vector<std::string>(keys.begin() + 10, keys.end()),
              (std::vector<std::string>{"residual_rms_m_before", "noise_sigma_m", "noise_estimated", "points", "scans",
                                        "T_base_lidar_initial", "covariance_laplace", "covariance_terms",
                                        "limited_by"}));
    EXPECT_EQ(keysOf(n["covariance_terms"]),
              (std::vector<std::string>{"point_noise", "jackknife", "association", "consider"}));
    EXPECT_EQ(Mat6(matrixOf(n["covariance_terms"]["association"]["covariance"])), l.covariance_association);
    EXPECT_EQ(n["limited_by"].as<std::string>(), l.limited_by);

    EXPECT_EQ(Mat4(matrixOf(n["T_base_lidar"])), l.T_base_lidar.matrix()) << l.name;
    EXPECT_EQ(Vec3(vectorOf(n["translation_m"])), l.T_base_lidar.translation());
    const Eigen::VectorXd q = vectorOf(n["quaternion_xyzw"]);
    ASSERT_EQ(q.size(), 4);
    EXPECT_GE(q(3), 0.0);
    const Mat3 R_q = Eigen::Quaterniond(q(3), q(0), q(1), q(2)).toRotationMatrix();
    EXPECT_LT((R_q - l.T_base_lidar.rotation()).norm(), 1e-12);
    // rpy_deg is intrinsic Z-Y-X: R = Rz(yaw) Ry(pitch) Rx(roll).
    const Eigen::VectorXd rpy = vectorOf(n["rpy_deg"]) / kRadToDeg;
    const Mat3 R_rpy = (Eigen::AngleAxisd(rpy(2), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy(1), Vec3::UnitY()) *
                        Eigen::AngleAxisd(rpy(0), Vec3::UnitX())).toRotationMatrix();
    EXPECT_LT((R_rpy - l.T_base_lidar.rotation()).norm(), 1e-12);
    EXPECT_EQ(Mat6(matrixOf(n["covariance"])), l.covariance);
    for (int i = 0; i < 3; ++i) {
      EXPECT_DOUBLE_EQ(n["stddev_rotation_deg"][i].as<double>(), std::sqrt(l.covariance(i, i)) * kRadToDeg);
      EXPECT_DOUBLE_EQ(n["stddev_translation_m"][i].as<double>(), std::sqrt(l.covariance(i + 3, i + 3)));
    }
    const YAML::Node o = n["observability"];
    const std::vector<std::string> okeys = keysOf(o);
    ASSERT_GE(okeys.size(), 3u);
    EXPECT_EQ(std::vector<std::string>(okeys.begin(), okeys.begin() + 3),
              (std::vector<std::string>{"weakest_direction", "weakest_stddev", "ok"}));
    EXPECT_EQ(Vec6(vectorOf(o["weakest_direction"])), l.observability.weakest_direction);
    EXPECT_EQ(o["weakest_stddev"].as<double>(), l.observability.weakest_stddev);
    EXPECT_EQ(o["ok"].as<bool>(), l.observability.ok);
    EXPECT_EQ(n["residual_rms_m"].as<double>(), l.residual_rms_m);
    EXPECT_EQ(n["features"].as<int>(), l.features);
  }

  ASSERT_EQ(y["pairs"].size(), r.pairs.size());
  for (std::size_t i = 0; i < r.pairs.size(); ++i) {
    const YAML::Node p = y["pairs"][i];
    EXPECT_EQ(p["a"].as<std::string>(), r.pairs[i].a);
    EXPECT_EQ(p["b"].as<std::string>(), r.pairs[i].b);
    EXPECT_EQ(Mat4(matrixOf(p["T_a_b"])), r.pairs[i].T_a_b.matrix());
    EXPECT_EQ(Mat6(matrixOf(p["covariance"])), r.pairs[i].covariance);
    EXPECT_EQ(p["shared_features"].as<int>(), r.pairs[i].shared_features);
  }

  const YAML::Node q = y["quality"];
  EXPECT_EQ(keysOf(q), (std::vector<std::string>{"map_thickness_m", "cost", "iterations", "runtime_s", "warnings"}));
  EXPECT_EQ(q["map_thickness_m"]["before"].as<double>(), r.map_thickness_m_before);
  EXPECT_EQ(q["map_thickness_m"]["after"].as<double>(), r.map_thickness_m_after);
  EXPECT_EQ(q["cost"]["initial"].as<double>(), r.cost_initial);
  EXPECT_EQ(q["cost"]["final"].as<double>(), r.cost_final);
  EXPECT_EQ(q["iterations"].as<int>(), r.iterations);
  EXPECT_EQ(keysOf(q["runtime_s"]), (std::vector<std::string>{"ingest", "association", "joint"}));
  EXPECT_EQ(q["runtime_s"]["joint"].as<double>(), 3.0);
  EXPECT_EQ(q["warnings"].as<std::vector<std::string>>(), r.warnings);
}

TEST(ResultsIo, JsonIsTheSameTreeAsYaml) {
  CalibrationResult r = test::syntheticResult();
  r.lidars[2].covariance(5, 5) = std::nan("");  // non-finite: .nan in YAML, null in JSON
  const fs::path dir = test::freshDir("json");
  io::writeResultFiles(r, dir.string());
  const YAML::Node y = YAML::LoadFile((dir / "results.yaml").string());
  const nlohmann::json j = nlohmann::json::parse(test::readFile(dir / "results.json"));
  expectSameTree(y, j, "");
  EXPECT_TRUE(j["lidars"]["rear left"]["covariance"][5][5].is_null());
  EXPECT_TRUE(std::isnan(y["lidars"]["rear left"]["covariance"][5][5].as<double>()));
  EXPECT_EQ(j["lidars"]["yes"]["features"].get<int>(), r.lidars[1].features);
}

TEST(ResultsIo, WriteThenReadGivesTheSameResult) {
  const CalibrationResult r = test::syntheticResult(23);
  const fs::path dir = test::freshDir("roundtrip");
  io::writeResultFiles(r, dir.string());
  const CalibrationResult b = io::readResults((dir / "results.yaml").string());

  EXPECT_EQ(b.rigcal_version, r.rigcal_version);
  EXPECT_EQ(b.status, r.status);
  EXPECT_EQ(b.base_lidar, r.base_lidar);
  ASSERT_EQ(b.lidars.size(), r.lidars.size());
  for (std::size_t k = 0; k < r.lidars.size(); ++k) {
    const LidarResult &x = r.lidars[k], &y = b.lidars[k];
    EXPECT_EQ(y.name, x.name);
    expectSameTransform(y.T_base_lidar, x.T_base_lidar);
    expectSameTransform(y.T_base_lidar_initial, x.T_base_lidar_initial);
    EXPECT_EQ(y.covariance, x.covariance);
    EXPECT_EQ(y.covariance_laplace, x.covariance_laplace);
    EXPECT_EQ(y.covariance_point_noise, x.covariance_point_noise);
    EXPECT_EQ(y.covariance_jackknife, x.covariance_jackknife);
    EXPECT_EQ(y.covariance_association, x.covariance_association);
    EXPECT_EQ(y.covariance_consider, x.covariance_consider);
    EXPECT_EQ(y.limited_by, x.limited_by);
    EXPECT_EQ(y.observability.weakest_direction, x.observability.weakest_direction);
    EXPECT_EQ(y.observability.weakest_stddev, x.observability.weakest_stddev);
    EXPECT_EQ(y.observability.weakest_is_rotation, x.observability.weakest_is_rotation);
    EXPECT_EQ(y.observability.ok, x.observability.ok);
    EXPECT_EQ(y.observability.description, x.observability.description);
    EXPECT_EQ(y.residual_rms_m_before, x.residual_rms_m_before);
    EXPECT_EQ(y.residual_rms_m, x.residual_rms_m);
    EXPECT_EQ(y.noise_sigma_m, x.noise_sigma_m);
    EXPECT_EQ(y.noise_estimated, x.noise_estimated);
    EXPECT_EQ(y.features, x.features);
    EXPECT_EQ(y.points, x.points);
    EXPECT_EQ(y.scans, x.scans);
  }
  ASSERT_EQ(b.pairs.size(), r.pairs.size());
  for (std::size_t i = 0; i < r.pairs.size(); ++i) {
    EXPECT_EQ(b.pairs[i].a, r.pairs[i].a);
    EXPECT_EQ(b.pairs[i].b, r.pairs[i].b);
    expectSameTransform(b.pairs[i].T_a_b, r.pairs[i].T_a_b);
    EXPECT_EQ(b.pairs[i].covariance, r.pairs[i].covariance);
    EXPECT_EQ(b.pairs[i].shared_features, r.pairs[i].shared_features);
  }
  EXPECT_EQ(b.keyframe_stamps_ns, r.keyframe_stamps_ns);
  ASSERT_EQ(b.T_W_B.size(), r.T_W_B.size());
  for (std::size_t j = 0; j < r.T_W_B.size(); ++j) {
    // poses.txt holds 9 decimals (TUM), so the poses come back to 1e-9.
    EXPECT_LT((b.T_W_B[j].matrix() - r.T_W_B[j].matrix()).cwiseAbs().maxCoeff(), 2e-9) << j;
  }
  EXPECT_EQ(b.map_thickness_m_before, r.map_thickness_m_before);
  EXPECT_EQ(b.map_thickness_m_after, r.map_thickness_m_after);
  EXPECT_EQ(b.cost_initial, r.cost_initial);
  EXPECT_EQ(b.cost_final, r.cost_final);
  EXPECT_EQ(b.iterations, r.iterations);
  ASSERT_EQ(b.runtime.size(), r.runtime.size());
  for (std::size_t i = 0; i < r.runtime.size(); ++i) {
    EXPECT_EQ(b.runtime[i].name, r.runtime[i].name);
    EXPECT_EQ(b.runtime[i].seconds, r.runtime[i].seconds);
  }
  ASSERT_EQ(b.history.size(), r.history.size());
  for (std::size_t i = 0; i < r.history.size(); ++i) {
    EXPECT_EQ(b.history[i].name, r.history[i].name);
    EXPECT_EQ(b.history[i].cost, r.history[i].cost);
    EXPECT_EQ(b.history[i].iterations, r.history[i].iterations);
    EXPECT_EQ(b.history[i].termination, r.history[i].termination);
  }
  EXPECT_EQ(b.warnings, r.warnings);
  EXPECT_EQ(b.covisibility, r.covisibility);
  EXPECT_EQ(b.thickness_before_m, r.thickness_before_m);
  EXPECT_EQ(b.thickness_after_m, r.thickness_after_m);
  EXPECT_EQ(b.config_echo, r.config_echo);
}

TEST(ResultsIo, PosesAreTumOfTheKeyframes) {
  const CalibrationResult r = test::syntheticResult();
  const fs::path dir = test::freshDir("poses");
  io::writePosesTum((dir / "poses.txt").string(), r);
  const std::vector<StampedPose> poses = readTumPoses((dir / "poses.txt").string());
  ASSERT_EQ(poses.size(), r.T_W_B.size());
  for (std::size_t j = 0; j < poses.size(); ++j) {
    EXPECT_EQ(poses[j].stamp_ns, r.keyframe_stamps_ns[j]);
    EXPECT_LT(translationDistance(poses[j].T_W_B, r.T_W_B[j]), 2e-9);
    EXPECT_LT(rotationDistance(poses[j].T_W_B, r.T_W_B[j]), 2e-9);
  }
  CalibrationResult broken = r;
  broken.T_W_B.pop_back();
  EXPECT_THROW(io::writePosesTum((dir / "poses2.txt").string(), broken), Error);
}

TEST(ResultsIo, StatusesAndAResultWithoutPosesRoundTrip) {
  for (const CalibrationStatus s : {CalibrationStatus::kDegenerate, CalibrationStatus::kNotConverged}) {
    CalibrationResult r = test::syntheticResult();
    r.status = s;
    r.T_W_B.clear();
    r.keyframe_stamps_ns.clear();
    const fs::path dir = test::freshDir(std::string("status_") + toString(s));
    EXPECT_EQ(io::writeResultFiles(r, dir.string()).size(), 2u);  // no poses.txt without poses
    EXPECT_FALSE(fs::exists(dir / "poses.txt"));
    const CalibrationResult b = io::readResults((dir / "results.yaml").string());
    EXPECT_EQ(b.status, s);
    EXPECT_TRUE(b.T_W_B.empty());
  }
}

namespace {

// Writes results.yaml, applies `edit` to its text, and returns the reader's error message.
std::string readerError(const std::string& name, const std::function<void(std::string&)>& edit) {
  const fs::path dir = test::freshDir("err_" + name);
  CalibrationResult r = test::syntheticResult();
  r.T_W_B.clear();
  r.keyframe_stamps_ns.clear();
  std::string text = io::resultsYamlText(r);
  edit(text);
  std::ofstream((dir / "results.yaml").string()) << text;
  try {
    io::readResults((dir / "results.yaml").string());
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kData);
    return e.what();
  }
  return "(no error)";
}

void replaceFirst(std::string& s, const std::string& from, const std::string& to) {
  const std::size_t at = s.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  s.replace(at, from.size(), to);
}

int lineOf(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  return at == std::string::npos ? -1 : 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
}

}  // namespace

TEST(ResultsIo, ReaderNamesFileLineAndKey) {
  // A missing contract key.
  std::string e = readerError("missing", [](std::string& t) { replaceFirst(t, "    residual_rms_m:", "    residual_rms_x:"); });
  EXPECT_NE(e.find("results.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("lidars.top.residual_rms_m: missing"), std::string::npos) << e;

  // A wrong type, with the line it is on.
  CalibrationResult r = test::syntheticResult();
  const std::string text = io::resultsYamlText(r);
  const int features_line = lineOf(text, "    features:");
  e = readerError("type", [](std::string& t) { replaceFirst(t, "    features: 300", "    features: many"); });
  EXPECT_NE(e.find("results.yaml:" + std::to_string(features_line) + ": lidars.top.features: expected an integer"),
            std::string::npos)
      << e;

  // A rotation that is not orthonormal.
  e = readerError("rigid", [](std::string& t) { replaceFirst(t, "      - [1, 0, 0, 0]", "      - [1.5, 0, 0, 0]"); });
  EXPECT_NE(e.find("lidars.top.T_base_lidar: expected a rigid 4x4"), std::string::npos) << e;

  // translation_m edited without the matrix.
  e = readerError("translation", [](std::string& t) { replaceFirst(t, "translation_m: [0, 0, 0]", "translation_m: [0, 0, 1]"); });
  EXPECT_NE(e.find("lidars.top.translation_m: disagrees with T_base_lidar"), std::string::npos) << e;

  // A status outside the three.
  e = readerError("status", [](std::string& t) { replaceFirst(t, "status: ok", "status: fine"); });
  EXPECT_NE(e.find("status: expected ok | degenerate | not_converged, found 'fine'"), std::string::npos) << e;

  // A base lidar that is not among the lidars.
  e = readerError("base", [](std::string& t) { replaceFirst(t, "base_lidar: top", "base_lidar: roof"); });
  EXPECT_NE(e.find("base_lidar: 'roof' is not among lidars"), std::string::npos) << e;

  // A wrong matrix size.
  e = readerError("size", [](std::string& t) { replaceFirst(t, "quaternion_xyzw: [0, 0, 0, 1]", "quaternion_xyzw: [0, 0, 1]"); });
  EXPECT_NE(e.find("lidars.top.quaternion_xyzw: expected 4 numbers, found 3"), std::string::npos) << e;

  // Not YAML at all.
  e = readerError("syntax", [](std::string& t) { t = "lidars: [unclosed\n"; });
  EXPECT_NE(e.find("not valid YAML"), std::string::npos) << e;

  EXPECT_THROW(io::readResults("/nonexistent/results.yaml"), Error);
}

#include "rigcal/sim/rig_yaml.h"

#include <yaml-cpp/yaml.h>

#include "rigcal/core/error.h"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace rigcal::sim {

namespace {
constexpr double kDeg = M_PI / 180.0;

struct ParseError {
  std::string message;
};

std::string where(const std::string& file, const YAML::Node& node, const std::string& key) {
  return file + ":" + std::to_string(node.Mark().line + 1) + ": " + key;
}

void checkKeys(const std::string& file, const YAML::Node& node, const std::string& context,
               const std::set<std::string>& allowed) {
  if (!node.IsMap()) throw ParseError{where(file, node, context) + ": expected a map"};
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>();
    if (!allowed.count(key)) {
      throw ParseError{where(file, kv.first, context + "." + key) + ": unknown key"};
    }
  }
}

template <typename T>
T get(const std::string& file, const YAML::Node& node, const std::string& key, T fallback) {
  const YAML::Node v = node[key];
  if (!v) return fallback;
  try {
    return v.as<T>();
  } catch (const YAML::Exception&) {
    throw ParseError{where(file, v, key) + ": wrong type (found '" + YAML::Dump(v) + "')"};
  }
}

std::vector<double> getList(const std::string& file, const YAML::Node& node,
                            const std::string& key, std::size_t size) {
  const YAML::Node v = node[key];
  if (!v) throw ParseError{where(file, node, key) + ": missing"};
  std::vector<double> out;
  try {
    out = v.as<std::vector<double>>();
  } catch (const YAML::Exception&) {
    throw ParseError{where(file, v, key) + ": expected a list of numbers"};
  }
  if (size && out.size() != size) {
    throw ParseError{where(file, v, key) + ": expected " + std::to_string(size) + " numbers, found " +
                     std::to_string(out.size())};
  }
  return out;
}

sim::RigLidar parseLidar(const std::string& file, const std::string& name, const YAML::Node& n) {
  checkKeys(file, n, name,
            {"type", "vertical_angles_deg", "channels", "vertical_fov_deg", "azimuth_resolution_deg",
             "fov_shape", "fov_h_deg", "fov_v_deg", "point_rate_hz", "prism_rate_hz", "prism_ratio",
             "scan_period_s", "min_range_m", "max_range_m", "noise", "extrinsic", "clock_offset_s"});
  sim::RigLidar l;
  l.name = name;
  sim::LidarModel& m = l.model;
  const std::string type = get<std::string>(file, n, "type", "spinning");
  if (!sim::parseLidarKind(type, &m.kind)) {
    throw ParseError{where(file, n["type"], name + ".type") + ": expected spinning | rosette, found '" + type + "'"};
  }
  if (n["vertical_angles_deg"]) {
    m.vertical_angles_deg = getList(file, n, "vertical_angles_deg", 0);
  } else if (n["channels"]) {
    const int channels = get<int>(file, n, "channels", 0);
    const std::vector<double> fov = getList(file, n, "vertical_fov_deg", 2);
    for (int c = 0; c < channels; ++c) {
      m.vertical_angles_deg.push_back(channels == 1 ? fov[0] : fov[0] + (fov[1] - fov[0]) * c / (channels - 1));
    }
  }
  m.azimuth_resolution_deg = get(file, n, "azimuth_resolution_deg", m.azimuth_resolution_deg);
  const std::string shape = get<std::string>(file, n, "fov_shape", "circular");
  if (shape == "circular") {
    m.fov_shape = sim::FovShape::kCircular;
  } else if (shape == "rectangular") {
    m.fov_shape = sim::FovShape::kRectangular;
  } else {
    throw ParseError{where(file, n["fov_shape"], name + ".fov_shape") + ": expected circular | rectangular"};
  }
  m.fov_h_deg = get(file, n, "fov_h_deg", m.fov_h_deg);
  m.fov_v_deg = get(file, n, "fov_v_deg", m.fov_shape == sim::FovShape::kCircular ? m.fov_h_deg : m.fov_v_deg);
  m.point_rate_hz = get(file, n, "point_rate_hz", m.point_rate_hz);
  m.prism_rate_hz = get(file, n, "prism_rate_hz", m.prism_rate_hz);
  m.prism_ratio = get(file, n, "prism_ratio", m.prism_ratio);
  m.scan_period_s = get(file, n, "scan_period_s", m.scan_period_s);
  m.min_range_m = get(file, n, "min_range_m", m.min_range_m);
  m.max_range_m = get(file, n, "max_range_m", m.max_range_m);
  if (const YAML::Node noise = n["noise"]) {
    checkKeys(file, noise, name + ".noise", {"range_sigma_m", "angle_sigma_deg", "dropout"});
    m.noise.range_sigma_m = get(file, noise, "range_sigma_m", m.noise.range_sigma_m);
    m.noise.angle_sigma_deg = get(file, noise, "angle_sigma_deg", m.noise.angle_sigma_deg);
    m.noise.dropout = get(file, noise, "dropout", m.noise.dropout);
  }
  if (const YAML::Node e = n["extrinsic"]) {
    checkKeys(file, e, name + ".extrinsic", {"translation_m", "rpy_deg"});
    const std::vector<double> t = getList(file, e, "translation_m", 3);
    const std::vector<double> rpy = getList(file, e, "rpy_deg", 3);
    l.T_B_L = makeSE3(rotationFromRpy(Vec3(rpy[0], rpy[1], rpy[2]) * kDeg), Vec3(t[0], t[1], t[2]));
  }
  l.clock_offset_s = get(file, n, "clock_offset_s", 0.0);
  return l;
}

// Emitter helpers: matrices as flow rows, vectors as flow lists.
void emitVector(YAML::Emitter& out, const std::vector<double>& v) {
  out << YAML::Flow << YAML::BeginSeq;
  for (double x : v) out << (x == 0.0 ? 0.0 : x);  // no "-0"
  out << YAML::EndSeq;
}

void emitMatrix(YAML::Emitter& out, const Mat4& M) {
  out << YAML::Flow << YAML::BeginSeq;
  for (int r = 0; r < 4; ++r) {
    out << YAML::Flow << YAML::BeginSeq;
    for (int c = 0; c < 4; ++c) out << (std::abs(M(r, c)) < 1e-15 ? 0.0 : M(r, c));
    out << YAML::EndSeq;
  }
  out << YAML::EndSeq;
}

std::vector<double> rpyDeg(const SE3& T) {
  const Vec3 rpy = rpyFromRotation(T.linear()) / kDeg;
  return {rpy.x(), rpy.y(), rpy.z()};
}

std::vector<double> translation(const SE3& T) {
  return {T.translation().x(), T.translation().y(), T.translation().z()};
}

bool writeText(const std::string& path, const std::string& text, std::string* error) {
  std::ofstream f(path, std::ios::trunc);
  f << text << "\n";
  f.close();
  if (!f) {
    if (error) *error = path + ": cannot write";
    return false;
  }
  return true;
}
}  // namespace

RigFileResult loadRigFile(const std::string& path) {
  RigFileResult result;
  try {
    const YAML::Node root = YAML::LoadFile(path);
    checkKeys(path, root, "rig", {"name", "base_lidar", "lidars"});
    result.rig.name = get<std::string>(path, root, "name", "");
    result.rig.base_lidar = get<std::string>(path, root, "base_lidar", "");
    const YAML::Node lidars = root["lidars"];
    if (!lidars || !lidars.IsMap()) throw ParseError{path + ": lidars: expected a map of lidars"};
    for (const auto& kv : lidars) {
      result.rig.lidars.push_back(parseLidar(path, kv.first.as<std::string>(), kv.second));
    }
    result.ok = true;
  } catch (const ParseError& e) {
    result.error = e.message;
  } catch (const YAML::Exception& e) {
    result.error = path + ": " + e.what();
  }
  return result;
}

bool writeGroundTruth(const std::string& path, const SimulationResult& r,
                      const GroundTruthInfo& info, std::string* error) {
  YAML::Emitter out;
  out.SetDoublePrecision(12);
  out << YAML::BeginMap;
  out << YAML::Key << "frame_convention" << YAML::Value
      << "T_base_lidar maps points from the lidar frame into the base lidar frame; T_world_base "
         "maps base points into W = the base lidar frame at the first keyframe";
  out << YAML::Key << "scene" << YAML::Value << r.scene_name;
  out << YAML::Key << "rig" << YAML::Value << info.rig_name;
  out << YAML::Key << "sweep_mode" << YAML::Value << info.sweep_mode;
  out << YAML::Key << "seed" << YAML::Value << info.seed;
  out << YAML::Key << "command" << YAML::Value << info.command;
  out << YAML::Key << "base_lidar" << YAML::Value << r.base_lidar;
  out << YAML::Key << "lidars" << YAML::Value << YAML::BeginMap;
  for (const sim::SimulatedLidar& l : r.lidars) {
    const Eigen::Quaterniond q(l.T_B_L.linear());
    out << YAML::Key << l.name << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "T_base_lidar" << YAML::Value;
    emitMatrix(out, l.T_B_L.matrix());
    out << YAML::Key << "translation_m" << YAML::Value;
    emitVector(out, translation(l.T_B_L));
    out << YAML::Key << "quaternion_xyzw" << YAML::Value;
    emitVector(out, {q.x(), q.y(), q.z(), q.w()});
    out << YAML::Key << "rpy_deg" << YAML::Value;
    emitVector(out, rpyDeg(l.T_B_L));
    out << YAML::Key << "clock_offset_s" << YAML::Value << l.clock_offset_s;
    out << YAML::Key << "noise" << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "range_sigma_m" << YAML::Value << l.range_sigma_m;
    out << YAML::Key << "angle_sigma_deg" << YAML::Value << l.angle_sigma_deg << YAML::EndMap;
    out << YAML::Key << "scans" << YAML::Value << l.scans.size();
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  out << YAML::Key << "keyframes" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (std::int64_t s : r.keyframe_stamps_ns) out << s;
  out << YAML::EndSeq;
  if (!r.stop_windows_ns.empty()) {
    // Recorded stop-and-go: the still window of every stop.
    out << YAML::Key << "stops" << YAML::Value << YAML::BeginSeq;
    for (const auto& [first, last] : r.stop_windows_ns)
      out << YAML::Flow << YAML::BeginMap << YAML::Key << "still_from_ns" << YAML::Value << first << YAML::Key
          << "still_to_ns" << YAML::Value << last << YAML::EndMap;
    out << YAML::EndSeq;
  }
  out << YAML::Key << "poses" << YAML::Value << YAML::BeginSeq;
  for (const StampedPose& p : r.poses) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "stamp_ns" << YAML::Value << p.stamp_ns;
    out << YAML::Key << "T_world_base" << YAML::Value;
    emitMatrix(out, p.T_W_B.matrix());
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "planes" << YAML::Value << YAML::BeginSeq;
  for (const sim::ScenePlane& p : r.planes) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "id" << YAML::Value << p.id;
    out << YAML::Key << "normal_W" << YAML::Value;
    emitVector(out, {p.normal.x(), p.normal.y(), p.normal.z()});
    out << YAML::Key << "offset_m" << YAML::Value << p.offset << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::EndMap;
  if (!out.good()) {
    if (error) *error = path + ": " + out.GetLastError();
    return false;
  }
  return writeText(path, out.c_str(), error);
}

bool writeCalibrationConfig(const std::string& path, const std::string& data_dir,
                            const SimulationResult& r,
                            const std::map<std::string, InitialExtrinsic>& initial,
                            std::string* error) {
  YAML::Emitter out;
  out.SetDoublePrecision(12);
  out << YAML::BeginMap;
  out << YAML::Key << "data" << YAML::Value << data_dir;
  out << YAML::Key << "base_lidar" << YAML::Value << r.base_lidar;
  out << YAML::Key << "lidars" << YAML::Value << YAML::BeginMap;
  for (const sim::SimulatedLidar& l : r.lidars) {
    out << YAML::Key << l.name << YAML::Value << YAML::BeginMap;
    if (l.name != r.base_lidar) {
      const auto it = initial.find(l.name);
      const InitialExtrinsic guess = it == initial.end() ? InitialExtrinsic{true, SE3::Identity()} : it->second;
      out << YAML::Key << "initial_extrinsic" << YAML::Value;
      if (guess.automatic) {
        out << "auto";
      } else {
        out << YAML::Flow << YAML::BeginMap << YAML::Key << "translation_m" << YAML::Value;
        emitVector(out, translation(guess.T_B_L));
        out << YAML::Key << "rpy_deg" << YAML::Value;
        emitVector(out, rpyDeg(guess.T_B_L));
        out << YAML::EndMap;
      }
    }
    out << YAML::Key << "noise" << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "range_sigma_m" << YAML::Value << l.range_sigma_m;
    out << YAML::Key << "angle_sigma_deg" << YAML::Value << l.angle_sigma_deg << YAML::EndMap;
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  out << YAML::Key << "capture" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
      << "mode" << YAML::Value << "sweep" << YAML::EndMap;
  if (!r.stop_windows_ns.empty())  // one continuous recording of a stop-and-go rotation
    out << YAML::Key << "keyframes" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "stop_detection"
        << YAML::Value << YAML::BeginMap << YAML::Key << "enabled" << YAML::Value << true << YAML::EndMap
        << YAML::EndMap;
  out << YAML::EndMap;
  if (!out.good()) {
    if (error) *error = path + ": " + out.GetLastError();
    return false;
  }
  return writeText(path, out.c_str(), error);
}

std::map<std::string, SE3> readGroundTruthExtrinsics(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw Error(ErrorKind::kData, path, std::string("cannot read: ") + e.what());
  }
  std::map<std::string, SE3> out;
  if (!root["lidars"] || !root["lidars"].IsMap()) throw Error(ErrorKind::kData, path, "lidars: missing");
  for (const auto& kv : root["lidars"]) {
    const std::string name = kv.first.as<std::string>();
    const YAML::Node T = kv.second["T_base_lidar"];
    if (!T || !T.IsSequence() || T.size() != 4)
      throw Error(ErrorKind::kData, path, "lidars." + name + ".T_base_lidar: expected a 4x4 matrix");
    Mat4 M;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) M(r, c) = T[r][c].as<double>();
    SE3 X = SE3::Identity();
    X.matrix() = M;
    out[name] = X;
  }
  return out;
}

}  // namespace rigcal::sim

// YAML -> Config. Each section is read through a MapReader (config_reader.h) that knows its key
// path, marks the keys it reads and rejects the rest, so an unknown key or a wrong type is always
// an error naming file, line and key. Absent keys keep the struct's in-class default. The calibrate
// sections (solver, association, initial_guess, trajectory, covariance) are in config_sections.cpp.
#include "rigcal/io/config.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "config_reader.h"
#include "rigcal/core/error.h"

namespace rigcal {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

using config_detail::describe;
using config_detail::MapReader;
using config_detail::num;

// A ROS bag by its name: .mcap, .db3, .bag, or a rosbag2 folder (one holding metadata.yaml).
bool isBagPath(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".mcap" || ext == ".db3" || ext == ".bag") return true;
  std::error_code ec;
  return std::filesystem::is_regular_file(std::filesystem::path(path) / "metadata.yaml", ec);
}

bool isAuto(const YAML::Node& n) { return n.IsScalar() && n.Scalar() == "auto"; }

void bindLidar(MapReader& r, LidarSettings& l) {
  r.known({"initial_extrinsic", "noise", "min_range_m", "max_range_m", "topic"});
  r.text("topic", l.topic);
  if (r.has("initial_extrinsic")) {
    const YAML::Node n = r.take("initial_extrinsic");
    if (isAuto(n)) {
      l.initial_extrinsic.reset();
    } else {
      MapReader e(n, r.keyPath("initial_extrinsic"), r.file());
      if (!n.IsMap()) e.fail(n, "expected {translation_m: [x, y, z], rpy_deg: [roll, pitch, yaw]} or auto");
      e.known({"translation_m", "rpy_deg"});
      const Vec3 t = e.vec3(e.require("translation_m"), "translation_m");
      const Vec3 rpy_deg = e.vec3(e.require("rpy_deg"), "rpy_deg");
      e.finish();
      l.initial_extrinsic = makeSE3(rotationFromRpy(rpy_deg * kDegToRad), t);
    }
  }
  if (r.has("noise")) {
    const YAML::Node n = r.take("noise");
    if (isAuto(n)) {
      l.noise.reset();
    } else {
      LidarNoiseSettings noise;
      MapReader m(n, r.keyPath("noise"), r.file());
      m.known({"range_sigma_m", "angle_sigma_deg"});
      m.number("range_sigma_m", noise.range_sigma_m, 0.0, 10.0, true);
      m.number("angle_sigma_deg", noise.angle_sigma_deg, 0.0, 10.0);
      m.finish();
      std::string why;
      if (!noise.isValid(&why)) m.fail(config_detail::fieldNode(n, why.substr(0, why.find(' '))), why);
      l.noise = noise;
    }
  }
  r.number("min_range_m", l.min_range_m, 0.0, 1e4);
  r.number("max_range_m", l.max_range_m, 0.0, 1e4, true);
  if (l.max_range_m <= l.min_range_m)
    r.fail(r.has("max_range_m") ? r.constNode()["max_range_m"] : r.node(),
           "max_range_m must exceed min_range_m", "max_range_m");
  r.finish();
}

void bindCapture(MapReader& r, CaptureSettings& c) {
  r.known({"mode", "time_field", "time_unit", "time_reference", "min_valid_points"});
  if (r.has("mode")) {
    const YAML::Node n = r.take("mode");
    const std::string v = n.IsScalar() ? n.Scalar() : "";
    if (v == "sweep") c.mode = CaptureMode::kSweep;
    else if (v == "static") c.mode = CaptureMode::kStatic;
    else r.fail(n, "expected sweep or static, found " + describe(n), "mode");
  }
  r.text("time_field", c.time_field);
  if (r.has("time_unit")) {
    const YAML::Node n = r.take("time_unit");
    const std::string v = n.IsScalar() ? n.Scalar() : "";
    if (v == "s") c.time_unit_s = 1.0;
    else if (v == "ms") c.time_unit_s = 1e-3;
    else if (v == "us") c.time_unit_s = 1e-6;
    else if (v == "ns") c.time_unit_s = 1e-9;
    else r.fail(n, "expected s, ms, us or ns, found " + describe(n), "time_unit");
  }
  if (r.has("time_reference")) {
    const YAML::Node n = r.take("time_reference");
    const std::string v = n.IsScalar() ? n.Scalar() : "";
    if (v == "auto") c.time_reference = TimeReference::kAuto;
    else if (v == "relative") c.time_reference = TimeReference::kRelative;
    else if (v == "absolute") c.time_reference = TimeReference::kAbsolute;
    else r.fail(n, "expected auto, relative or absolute, found " + describe(n), "time_reference");
  }
  long long min_points = static_cast<long long>(c.min_valid_points);
  r.integer("min_valid_points", min_points, 0, 100'000'000);
  c.min_valid_points = static_cast<std::size_t>(min_points);
  r.finish();
}

const config_detail::Names<StopMotionSource> kStopMotionNames = {
    {"auto", StopMotionSource::kAuto}, {"poses", StopMotionSource::kPoses}, {"lidar", StopMotionSource::kLidar}};

void bindStopDetection(MapReader& r, StopDetectionSettings& s) {
  r.known({"enabled", "motion", "still_angle_deg", "still_distance_m", "min_scans", "max_scans", "voxel_m"});
  r.boolean("enabled", s.enabled);
  config_detail::choice(r, "motion", s.motion, kStopMotionNames);
  r.number("still_angle_deg", s.still_angle_deg, 0.0, 180.0, true);
  r.number("still_distance_m", s.still_distance_m, 0.0, 1e4, true);
  config_detail::integerField(r, "min_scans", s.min_scans, 1, 1'000'000);
  config_detail::integerField(r, "max_scans", s.max_scans, 0, 1'000'000);
  r.number("voxel_m", s.voxel_m, 0.0, 1e3, true);
}

void bindKeyframes(MapReader& r, KeyframeSettings& k) {
  r.known({"angle_deg", "distance_m", "stop_and_go", "still_angle_deg", "still_distance_m", "stop_detection"});
  r.number("angle_deg", k.angle_deg, 0.0, 180.0, true);
  r.number("distance_m", k.distance_m, 0.0, 1e4, true);
  r.boolean("stop_and_go", k.stop_and_go);
  r.number("still_angle_deg", k.still_angle_deg, 0.0, 180.0, true);
  r.number("still_distance_m", k.still_distance_m, 0.0, 1e4, true);
  config_detail::section(r, "stop_detection", k.stop_detection, bindStopDetection);
  r.finish();
}


Config bindConfig(const YAML::Node& root, const std::string& file, const std::string& base_dir) {
  Config c;
  c.source_path = file;
  MapReader r(root, "", file);
  if (root.IsNull()) r.fail(root, "empty config: expected at least data, base_lidar and lidars");
  r.known({"data", "poses", "poses_topic", "base_lidar", "lidars", "capture", "keyframes", "solver", "association",
           "initial_guess", "trajectory", "covariance", "uncertainty", "check", "threads"});

  // `data`: a sweep directory, or one ROS bag (.mcap, .db3, .bag, a rosbag2 folder) or a list of them.
  const YAML::Node data = r.require("data");
  const auto resolve = [&](const std::string& p) {
    std::filesystem::path path(p);
    if (path.is_relative()) path = std::filesystem::path(base_dir) / path;
    return path.lexically_normal().string();
  };
  if (data.IsSequence() && data.size() > 0) {
    for (const auto& item : data) {
      if (!item.IsScalar() || item.Scalar().empty() || !isBagPath(resolve(item.Scalar())))
        r.fail(item, "expected a ROS bag (.mcap, .db3, .bag or a rosbag2 folder), found " + describe(item), "data");
      c.bags.push_back(resolve(item.Scalar()));
    }
    c.data_dir = std::filesystem::path(c.bags.front()).parent_path().string();
  } else {
    if (!data.IsScalar() || data.Scalar().empty())
      r.fail(data, "expected a folder path or a ROS bag, found " + describe(data), "data");
    c.data_dir = resolve(data.Scalar());
    if (isBagPath(c.data_dir)) {
      c.bags.push_back(c.data_dir);
      c.data_dir = std::filesystem::path(c.data_dir).parent_path().string();
    }
  }
  if (r.has("poses")) {
    std::string poses;
    r.text("poses", poses);
    if (!poses.empty()) c.poses_path = resolve(poses);
  }
  if (r.has("poses_topic")) {
    r.text("poses_topic", c.poses_topic);
    if (c.bags.empty() && !c.poses_topic.empty())
      r.fail(r.constNode()["poses_topic"], "a pose topic is read from a ROS bag, but `data` is a sweep directory",
             "poses_topic");
  }

  const YAML::Node base = r.require("base_lidar");
  if (!base.IsScalar()) r.fail(base, "expected a lidar name, found " + describe(base), "base_lidar");
  c.base_lidar = base.Scalar();

  const YAML::Node lidars = r.require("lidars");
  if (!lidars.IsMap() || lidars.size() == 0)
    r.fail(lidars, "expected a map of lidar names, found " + describe(lidars), "lidars");
  for (const auto& kv : lidars) {
    LidarSettings l;
    l.name = kv.first.as<std::string>();
    if (c.lidar(l.name)) r.fail(kv.first, "duplicate key", "lidars." + l.name);
    MapReader lr(kv.second, "lidars." + l.name, file);
    bindLidar(lr, l);
    if (c.bags.empty() && !l.topic.empty())
      lr.fail(lr.constNode()["topic"], "a topic names the lidar's messages in a ROS bag, but `data` is a sweep directory",
              "topic");
    if (!c.bags.empty() && l.topic.empty())
      lr.fail(kv.second, "required key 'topic' is missing: `data` is a ROS bag, name the lidar's PointCloud2 / CustomMsg topic");
    c.lidars.push_back(l);
  }
  const LidarSettings* b = c.lidar(c.base_lidar);
  if (!b) r.fail(base, "'" + c.base_lidar + "' is not one of the lidars", "base_lidar");
  if (b->initial_extrinsic && (rotationDistance(*b->initial_extrinsic, SE3::Identity()) > 1e-12 ||
                               b->initial_extrinsic->translation().norm() > 1e-12))
    r.fail(static_cast<const YAML::Node&>(lidars)[c.base_lidar], "the base lidar's initial_extrinsic must be the identity (or absent)",
           "lidars." + c.base_lidar + ".initial_extrinsic");
  for (auto& l : c.lidars)
    if (l.name == c.base_lidar) l.initial_extrinsic = SE3::Identity();

  if (r.has("capture")) {
    MapReader cr(r.take("capture"), "capture", file);
    bindCapture(cr, c.capture);
  }
  if (r.has("keyframes")) {
    MapReader kr(r.take("keyframes"), "keyframes", file);
    bindKeyframes(kr, c.keyframes);
  }
  config_detail::bindCalibrateSections(r, c);
  long long threads = c.threads;
  r.integer("threads", threads, 0, 1024);
  c.threads = static_cast<int>(threads);
  r.finish();
  return c;
}

std::string vec(const Vec3& v) { return "[" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + "]"; }

}  // namespace

const LidarSettings* Config::lidar(const std::string& name) const {
  for (const auto& l : lidars)
    if (l.name == name) return &l;
  return nullptr;
}

ReadOptions Config::readOptions(const std::string& lidar_name) const {
  ReadOptions o;
  o.time_field = capture.time_field;
  o.time_unit_s = capture.time_unit_s;
  o.time_reference = capture.time_reference;
  o.min_valid_points = capture.min_valid_points;
  if (const LidarSettings* l = lidar(lidar_name)) {
    o.min_range_m = l->min_range_m;
    o.max_range_m = l->max_range_m;
  }
  return o;
}

Config parseConfig(const std::string& yaml_text, const std::string& source_name, const std::string& base_dir) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw Error(ErrorKind::kConfig, source_name + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  try {
    return bindConfig(root, source_name, base_dir);
  } catch (const YAML::Exception& e) {  // anything the binders did not anticipate
    throw Error(ErrorKind::kConfig, source_name + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

Config loadConfig(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(ErrorKind::kConfig, path, "cannot open the config file");
  std::stringstream text;
  text << in.rdbuf();
  const std::filesystem::path dir = std::filesystem::absolute(path).parent_path();
  return parseConfig(text.str(), path, dir.string());
}

std::string dumpConfig(const Config& c) {
  std::ostringstream o;
  if (c.bags.empty()) {
    o << "data: " << c.data_dir << "\n";
  } else {
    o << "data:\n";
    for (const auto& b : c.bags) o << "  - " << b << "\n";
  }
  if (!c.poses_path.empty()) o << "poses: " << c.poses_path << "\n";
  if (!c.poses_topic.empty()) o << "poses_topic: " << c.poses_topic << "\n";
  o << "base_lidar: " << c.base_lidar << "\nlidars:\n";
  for (const auto& l : c.lidars) {
    o << "  " << l.name << ":\n    initial_extrinsic: ";
    if (l.initial_extrinsic)
      o << "{translation_m: " << vec(l.initial_extrinsic->translation())
        << ", rpy_deg: " << vec(rpyFromRotation(l.initial_extrinsic->rotation()) / kDegToRad) << "}\n";
    else
      o << "auto\n";
    o << "    noise: ";
    if (l.noise)
      o << "{range_sigma_m: " << num(l.noise->range_sigma_m) << ", angle_sigma_deg: " << num(l.noise->angle_sigma_deg)
        << "}\n";
    else
      o << "auto\n";
    o << "    min_range_m: " << num(l.min_range_m) << "\n    max_range_m: " << num(l.max_range_m) << "\n";
    if (!l.topic.empty()) o << "    topic: " << l.topic << "\n";
  }
  const char* unit = c.capture.time_unit_s == 1e-3 ? "ms" : c.capture.time_unit_s == 1e-6 ? "us"
                     : c.capture.time_unit_s == 1e-9 ? "ns" : "s";
  const char* ref = c.capture.time_reference == TimeReference::kRelative ? "relative"
                    : c.capture.time_reference == TimeReference::kAbsolute ? "absolute" : "auto";
  o << "capture:\n  mode: " << (c.capture.mode == CaptureMode::kStatic ? "static" : "sweep")
    << "\n  time_field: \"" << c.capture.time_field << "\"\n  time_unit: " << unit << "\n  time_reference: " << ref
    << "\n  min_valid_points: " << c.capture.min_valid_points << "\n";
  o << "keyframes:\n  angle_deg: " << num(c.keyframes.angle_deg) << "\n  distance_m: " << num(c.keyframes.distance_m)
    << "\n  stop_and_go: " << (c.keyframes.stop_and_go ? "true" : "false")
    << "\n  still_angle_deg: " << num(c.keyframes.still_angle_deg)
    << "\n  still_distance_m: " << num(c.keyframes.still_distance_m) << "\n";
  const StopDetectionSettings& sd = c.keyframes.stop_detection;
  o << "  stop_detection:\n    enabled: " << (sd.enabled ? "true" : "false") << "\n    motion: "
    << (sd.motion == StopMotionSource::kPoses ? "poses" : sd.motion == StopMotionSource::kLidar ? "lidar" : "auto")
    << "\n    still_angle_deg: " << num(sd.still_angle_deg) << "\n    still_distance_m: " << num(sd.still_distance_m)
    << "\n    min_scans: " << sd.min_scans << "\n    max_scans: " << sd.max_scans
    << "\n    voxel_m: " << num(sd.voxel_m) << "\n";
  config_detail::dumpCalibrateSections(o, c);
  o << "threads: " << c.threads << "\n";
  return o.str();
}

}  // namespace rigcal

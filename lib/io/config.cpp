// YAML -> Config. Each section is read through a MapReader that knows its key path, marks the keys
// it reads and rejects the rest, so an unknown key or a wrong type is always an error naming
// file, line and key. Absent keys keep the struct's in-class default.
#include "io/config.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "io/error.h"

namespace rigcal {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> d(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) d[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = d[0];
    d[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = d[j];
      d[j] = std::min({d[j] + 1, d[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return d[b.size()];
}

std::string describe(const YAML::Node& n) {
  if (n.IsNull()) return "nothing";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a map";
  return "'" + n.Scalar() + "'";
}

class MapReader {
 public:
  MapReader(const YAML::Node& node, std::string path, const std::string& file)
      : node_(node), path_(std::move(path)), file_(file) {
    if (!node_.IsMap() && !node_.IsNull()) fail(node_, "expected a map, found " + describe(node_));
    std::set<std::string> seen;
    if (node_.IsMap())
      for (const auto& kv : node_)
        if (!seen.insert(kv.first.Scalar()).second) fail(kv.first, "duplicate key", kv.first.Scalar());
  }

  [[noreturn]] void fail(const YAML::Node& at, const std::string& what, const std::string& key = "") const {
    const std::string full = key.empty() ? path_ : (path_.empty() ? key : path_ + "." + key);
    const int line = at.Mark().line >= 0 ? at.Mark().line + 1 : 0;
    throw Error(ErrorKind::kConfig, file_ + ":" + std::to_string(line) + ": " + (full.empty() ? "" : full + ": ") + what);
  }

  bool has(const std::string& key) const { return node_.IsMap() && static_cast<bool>(constNode()[key]); }
  std::string keyPath(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  const std::string& file() const { return file_; }

  YAML::Node take(const std::string& key) {
    used_.insert(key);
    return node_.IsMap() ? constNode()[key] : YAML::Node();
  }
  YAML::Node require(const std::string& key) {
    if (!has(key)) fail(node_, "required key '" + key + "' is missing");
    return take(key);
  }

  void number(const std::string& key, double& out, double lo = -HUGE_VAL, double hi = HUGE_VAL, bool open_lo = false) {
    if (!has(key)) return;
    const YAML::Node n = take(key);
    out = asNumber(n, key);
    if (out < lo || out > hi || (open_lo && out == lo)) {
      std::ostringstream range;
      range << (open_lo ? "(" : "[") << lo << ", " << hi << "]";
      fail(n, "expected a value in " + range.str() + ", found " + n.Scalar(), key);
    }
  }
  void integer(const std::string& key, long long& out, long long lo, long long hi) {
    if (!has(key)) return;
    const YAML::Node n = take(key);
    long long v = 0;
    if (!n.IsScalar() || !YAML::convert<long long>::decode(n, v)) fail(n, "expected an integer, found " + describe(n), key);
    if (v < lo || v > hi)
      fail(n, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], found " + n.Scalar(), key);
    out = v;
  }
  void boolean(const std::string& key, bool& out) {
    if (!has(key)) return;
    const YAML::Node n = take(key);
    bool v = false;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) fail(n, "expected true or false, found " + describe(n), key);
    out = v;
  }
  void text(const std::string& key, std::string& out) {
    if (!has(key)) return;
    const YAML::Node n = take(key);
    if (!n.IsScalar()) fail(n, "expected a string, found " + describe(n), key);
    out = n.Scalar();
  }
  Vec3 vec3(const YAML::Node& n, const std::string& key) const {
    if (!n.IsSequence() || n.size() != 3) fail(n, "expected a list of 3 numbers, found " + describe(n), key);
    return Vec3(asNumber(n[0], key), asNumber(n[1], key), asNumber(n[2], key));
  }
  double asNumber(const YAML::Node& n, const std::string& key) const {
    double v = 0.0;
    if (!n.IsScalar() || n.Tag() == "!" || !YAML::convert<double>::decode(n, v) || !std::isfinite(v))
      fail(n, "expected a number, found " + describe(n), key);
    return v;
  }

  /// Unknown keys are errors (with the nearest known key as a hint).
  void finish() const {
    if (!node_.IsMap()) return;
    for (const auto& kv : node_) {
      const std::string key = kv.first.as<std::string>();
      if (used_.count(key)) continue;
      std::string hint;
      std::size_t best = 3;
      for (const auto& u : known_)
        if (const std::size_t d = editDistance(key, u); d < best) best = d, hint = " (did you mean '" + u + "'?)";
      fail(kv.first, "unknown key" + hint, key);
    }
  }
  /// Declares the keys of this section (for the unknown-key hint).
  void known(std::initializer_list<const char*> keys) { known_.insert(keys.begin(), keys.end()); }

  const YAML::Node& node() const { return node_; }
  /// Lookup without yaml-cpp's non-const operator[] (which may insert).
  const YAML::Node& constNode() const { return node_; }
  const std::string& path() const { return path_; }

 private:
  YAML::Node node_;
  std::string path_;
  std::string file_;
  std::set<std::string> used_;
  std::set<std::string> known_;
};

bool isAuto(const YAML::Node& n) { return n.IsScalar() && n.Scalar() == "auto"; }

void bindLidar(MapReader& r, LidarSettings& l) {
  r.known({"initial_extrinsic", "noise", "min_range_m", "max_range_m"});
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

void bindKeyframes(MapReader& r, KeyframeSettings& k) {
  r.known({"angle_deg", "distance_m", "stop_and_go", "still_angle_deg", "still_distance_m"});
  r.number("angle_deg", k.angle_deg, 0.0, 180.0, true);
  r.number("distance_m", k.distance_m, 0.0, 1e4, true);
  r.boolean("stop_and_go", k.stop_and_go);
  r.number("still_angle_deg", k.still_angle_deg, 0.0, 180.0, true);
  r.number("still_distance_m", k.still_distance_m, 0.0, 1e4, true);
  r.finish();
}

std::vector<double> numberList(MapReader& r, const std::string& key, const std::vector<double>& fallback) {
  if (!r.has(key)) return fallback;
  const YAML::Node n = r.take(key);
  if (!n.IsSequence()) r.fail(n, "expected a list of numbers, found " + describe(n), key);
  std::vector<double> out;
  for (const auto& e : n) out.push_back(r.asNumber(e, key));
  return out;
}

void bindUncertainty(MapReader& r, Config& c) {
  UncertaintySettings& u = c.uncertainty;
  r.known({"enabled", "jackknife_blocks", "grid_shifts", "root_size_factors", "consider_range_offset_m",
           "consider_range_scale", "consider_elevation_deg", "consider_azimuth_deg", "resolve_iterations", "max_stddev_rotation_deg", "max_stddev_translation_m"});
  r.boolean("enabled", u.enabled);
  long long blocks = u.jackknife_blocks, iterations = u.resolve_iterations;
  r.integer("jackknife_blocks", blocks, 0, 1000);
  r.integer("resolve_iterations", iterations, 1, 1000);
  u.jackknife_blocks = static_cast<int>(blocks);
  u.resolve_iterations = static_cast<int>(iterations);
  u.grid_shifts = numberList(r, "grid_shifts", u.grid_shifts);
  u.root_size_factors = numberList(r, "root_size_factors", u.root_size_factors);
  r.number("consider_range_offset_m", u.consider_range_offset_m, 0.0, 10.0);
  r.number("consider_range_scale", u.consider_range_scale, 0.0, 1.0);
  r.number("consider_elevation_deg", u.consider_elevation_deg, 0.0, 10.0);
  r.number("consider_azimuth_deg", u.consider_azimuth_deg, 0.0, 10.0);
  r.number("max_stddev_rotation_deg", c.max_stddev_rotation_deg, 0.0, 180.0, true);
  r.number("max_stddev_translation_m", c.max_stddev_translation_m, 0.0, 1e3, true);
  std::string why;
  if (!u.isValid(&why)) r.fail(r.node(), why);
  r.finish();
}

Config bindConfig(const YAML::Node& root, const std::string& file, const std::string& base_dir) {
  Config c;
  c.source_path = file;
  MapReader r(root, "", file);
  if (root.IsNull()) r.fail(root, "empty config: expected at least data, base_lidar and lidars");
  r.known({"data", "base_lidar", "lidars", "capture", "keyframes", "uncertainty", "threads"});

  const YAML::Node data = r.require("data");
  if (!data.IsScalar() || data.Scalar().empty()) r.fail(data, "expected a folder path, found " + describe(data), "data");
  std::filesystem::path dir(data.Scalar());
  if (dir.is_relative()) dir = std::filesystem::path(base_dir) / dir;
  c.data_dir = dir.lexically_normal().string();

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
  if (r.has("uncertainty")) {
    MapReader ur(r.take("uncertainty"), "uncertainty", file);
    bindUncertainty(ur, c);
  }
  long long threads = c.threads;
  r.integer("threads", threads, 0, 1024);
  c.threads = static_cast<int>(threads);
  r.finish();
  return c;
}

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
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
  o << "data: " << c.data_dir << "\nbase_lidar: " << c.base_lidar << "\nlidars:\n";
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
  const UncertaintySettings& u = c.uncertainty;
  auto list = [](const std::vector<double>& v) {
    std::string t = "[";
    for (std::size_t i = 0; i < v.size(); ++i) t += (i ? ", " : "") + num(v[i]);
    return t + "]";
  };
  o << "uncertainty:\n  enabled: " << (u.enabled ? "true" : "false") << "\n  jackknife_blocks: " << u.jackknife_blocks
    << "\n  grid_shifts: " << list(u.grid_shifts) << "\n  root_size_factors: " << list(u.root_size_factors)
    << "\n  consider_range_offset_m: " << num(u.consider_range_offset_m)
    << "\n  consider_range_scale: " << num(u.consider_range_scale)
    << "\n  consider_elevation_deg: " << num(u.consider_elevation_deg)
    << "\n  consider_azimuth_deg: " << num(u.consider_azimuth_deg)
    << "\n  resolve_iterations: " << u.resolve_iterations
    << "\n  max_stddev_rotation_deg: " << num(c.max_stddev_rotation_deg)
    << "\n  max_stddev_translation_m: " << num(c.max_stddev_translation_m) << "\n";
  o << "threads: " << c.threads << "\n";
  return o.str();
}

}  // namespace rigcal

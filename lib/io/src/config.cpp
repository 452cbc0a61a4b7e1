// YAML -> Config. Each section is read through a MapReader that knows its key path, marks the keys
// it reads and rejects the rest, so an unknown key or a wrong type is always an error naming
// file, line and key. Absent keys keep the struct's in-class default.
#include "rigcal/io/config.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include "rigcal/core/error.h"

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
    if (!has(key)) {
      // A misspelt required key is reported as what it is, with the key it should be.
      if (node_.IsMap())
        for (const auto& kv : node_) {
          const std::string k = kv.first.Scalar();
          if (!known_.count(k) && editDistance(k, key) < 3)
            fail(kv.first, "unknown key (did you mean '" + key + "'?)", k);
        }
      fail(node_, "required key '" + key + "' is missing");
    }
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
      // A key written without its unit suffix or cut short (`max_stddev_rotation`, `plane_thresh`).
      if (hint.empty())
        for (const auto& u : known_)
          if (u.size() > key.size() && u.compare(0, key.size(), key) == 0) {
            hint = " (did you mean '" + u + "'?)";
            break;
          }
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

// --- helpers for the solver / association / initial-guess / trajectory / covariance sections ---

void integerField(MapReader& r, const std::string& key, int& out, long long lo, long long hi) {
  long long v = out;
  r.integer(key, v, lo, hi);
  out = static_cast<int>(v);
}
void sizeField(MapReader& r, const std::string& key, std::size_t& out, long long lo, long long hi) {
  long long v = static_cast<long long>(out);
  r.integer(key, v, lo, hi);
  out = static_cast<std::size_t>(v);
}

template <typename E>
using Names = std::vector<std::pair<const char*, E>>;

/// "a, b or c"
template <typename E>
std::string alternatives(const Names<E>& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i)
    s += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + std::string(names[i].first);
  return s;
}

template <typename E>
E choiceOf(const MapReader& r, const YAML::Node& n, const std::string& key, const Names<E>& names) {
  if (n.IsScalar())
    for (const auto& [name, value] : names)
      if (n.Scalar() == name) return value;
  r.fail(n, "expected " + alternatives(names) + ", found " + describe(n), key);
}

template <typename E>
void choice(MapReader& r, const std::string& key, E& out, const Names<E>& names) {
  if (r.has(key)) out = choiceOf(r, r.take(key), key, names);
}

template <typename E>
const char* nameOf(E value, const Names<E>& names) {
  for (const auto& [name, v] : names)
    if (v == value) return name;
  return "unknown";
}

const Names<Stage> kStageNames = {{"poses", Stage::kPosesOnly}, {"extrinsics", Stage::kExtrinsicsOnly}, {"joint", Stage::kJoint}};
const Names<DampingKind> kDampingNames = {{"identity", DampingKind::kIdentity}, {"diagonal", DampingKind::kDiagonal}};
const Names<RobustKernel> kRobustNames = {
    {"none", RobustKernel::kNone}, {"huber", RobustKernel::kHuber}, {"cauchy", RobustKernel::kCauchy}};
const Names<IcpMethod> kIcpMethodNames = {{"point_to_point", IcpMethod::kPointToPointFs3r},
                                          {"point_to_plane", IcpMethod::kPointToPlane}};
const Names<IcpRobustKernel> kIcpKernelNames = {
    {"none", IcpRobustKernel::kNone}, {"huber", IcpRobustKernel::kHuber}, {"trimmed", IcpRobustKernel::kTrimmed}};

/// A list under `key` (absent: `out` unchanged); each item through `item(node, path)`.
template <typename T, typename F>
void list(MapReader& r, const std::string& key, std::vector<T>& out, F item) {
  if (!r.has(key)) return;
  const YAML::Node n = r.take(key);
  if (!n.IsSequence()) r.fail(n, "expected a list, found " + describe(n), key);
  std::vector<T> v;
  for (std::size_t i = 0; i < n.size(); ++i) v.push_back(item(n[i], key + "[" + std::to_string(i) + "]"));
  out = std::move(v);
}

/// The node of a dotted field path under `n` ("hand_eye.max_pairs"), or the deepest that exists.
/// (Never assigns a YAML::Node: that would rebind the tree's node.)
YAML::Node fieldNode(const YAML::Node& n, const std::string& field) {
  if (!n.IsMap() || field.empty()) return n;
  const std::size_t dot = std::min(field.find('.'), field.size());
  const YAML::Node child = n[field.substr(0, dot)];
  if (!child || child.Mark().line < 0) return n;
  return dot < field.size() ? fieldNode(child, field.substr(dot + 1)) : child;
}

/// Binds the sub-map `key` of r into `s` and then checks s.isValid: a failure is a config error
/// at that section ("<file>:<line>: <section>: <field> must be ...").
template <typename S, typename Bind>
void section(MapReader& r, const std::string& key, S& s, Bind bind) {
  if (!r.has(key)) return;
  const YAML::Node n = r.take(key);
  MapReader sr(n, r.keyPath(key), r.file());
  bind(sr, s);
  sr.finish();
  std::string why;
  if (s.isValid(&why)) return;
  // The line of the field the message names ("a.b must be ..."), when the file writes it.
  sr.fail(fieldNode(n, why.substr(0, why.find(' '))), why);
}

// Angles the struct keeps in radians are degrees in the config: v * M_PI / 180 in the order the
// struct default is written, so 0.1 deg reads as exactly the default 0.1 * M_PI / 180.0.
double radiansOf(double deg) { return deg * M_PI / 180.0; }
double degreesOf(double rad) { return rad * 180.0 / M_PI; }

void bindLm(MapReader& r, LmSettings& s) {
  r.known({"max_iterations", "initial_damping", "damping", "diagonal_floor", "max_damping", "step_tolerance_rad",
           "step_tolerance_m", "relative_cost_tolerance"});
  integerField(r, "max_iterations", s.max_iterations, 1, 1'000'000);
  r.number("initial_damping", s.initial_damping, 0.0, HUGE_VAL, true);
  choice(r, "damping", s.damping, kDampingNames);
  r.number("diagonal_floor", s.diagonal_floor, 0.0, HUGE_VAL, true);
  r.number("max_damping", s.max_damping, 0.0, HUGE_VAL, true);
  r.number("step_tolerance_rad", s.step_tolerance_rad, 0.0);
  r.number("step_tolerance_m", s.step_tolerance_m, 0.0);
  r.number("relative_cost_tolerance", s.relative_cost_tolerance, 0.0);
}

void bindRobust(MapReader& r, RobustSettings& s) {
  r.known({"kernel", "scale"});
  choice(r, "kernel", s.kernel, kRobustNames);
  r.number("scale", s.scale, 0.0, HUGE_VAL, true);
}

void bindSolver(MapReader& r, ScheduleSettings& s) {
  r.known({"rounds", "stages", "lm", "robust", "pose_stage_max_stddev_deg", "pose_stage_max_stddev_m"});
  integerField(r, "rounds", s.rounds, 1, 1000);
  list(r, "stages", s.stages, [&](const YAML::Node& n, const std::string& path) {
    return choiceOf(r, n, path, kStageNames);
  });
  if (r.has("stages") && s.stages.empty()) r.fail(r.constNode()["stages"], "expected at least one stage", "stages");
  section(r, "lm", s.stage.lm, bindLm);
  section(r, "robust", s.stage.robust, bindRobust);
  if (r.has("pose_stage_max_stddev_deg")) {
    double deg = degreesOf(s.stage.pose_stage_max_stddev_rad);
    r.number("pose_stage_max_stddev_deg", deg, 0.0, 180.0, true);
    s.stage.pose_stage_max_stddev_rad = radiansOf(deg);
  }
  r.number("pose_stage_max_stddev_m", s.stage.pose_stage_max_stddev_m, 0.0, 1e4, true);
}

void bindAssociation(MapReader& r, VoxelSettings& s) {
  r.known({"root_voxel_size_m", "max_depth", "plane_threshold", "line_floor", "outlier_sigma", "outlier_iterations",
           "min_points", "min_scans", "edge_features", "grid_reuse_tolerance_m", "schedule"});
  r.number("root_voxel_size_m", s.root_voxel_size_m, 0.0, 1e4, true);
  integerField(r, "max_depth", s.max_depth, 0, 16);
  r.number("plane_threshold", s.plane_threshold, 0.0, 1.0, true);
  r.number("line_floor", s.line_floor, 0.0, 1.0);
  r.number("outlier_sigma", s.outlier_sigma, 0.0, 1e3);
  integerField(r, "outlier_iterations", s.outlier_iterations, 1, 1000);
  integerField(r, "min_points", s.min_points, 3, 100'000'000);
  integerField(r, "min_scans", s.min_scans, 1, 100'000'000);
  r.boolean("edge_features", s.edge_features);
  r.number("grid_reuse_tolerance_m", s.grid_reuse_tolerance_m, 0.0, 1e4);
  list(r, "schedule", s.schedule, [&](const YAML::Node& n, const std::string& path) {
    AssociationRound round;
    if (!n.IsMap()) r.fail(n, "expected {root_voxel_size_m: L, plane_threshold: gamma}, found " + describe(n), path);
    MapReader rr(n, r.keyPath(path), r.file());
    rr.known({"root_voxel_size_m", "plane_threshold"});
    rr.number("root_voxel_size_m", round.root_voxel_size_m, 0.0, 1e4, true);
    rr.number("plane_threshold", round.plane_threshold, 0.0, 1.0, true);
    rr.finish();
    return round;
  });
}

void bindIcp(MapReader& r, IcpSettings& s) {
  r.known({"method", "kernel", "max_iterations", "max_correspondence_distance_m", "gate_rmse_factor",
           "min_correspondence_distance_m", "huber_delta_m", "trimmed_fraction", "normal_neighbors", "source_voxel_m",
           "convergence_rotation_rad", "convergence_translation_m", "min_correspondences"});
  choice(r, "method", s.method, kIcpMethodNames);
  choice(r, "kernel", s.kernel, kIcpKernelNames);
  integerField(r, "max_iterations", s.max_iterations, 1, 1'000'000);
  r.number("max_correspondence_distance_m", s.max_correspondence_distance_m, 0.0, 1e4, true);
  r.number("gate_rmse_factor", s.gate_rmse_factor, 0.0, 1e4);
  r.number("min_correspondence_distance_m", s.min_correspondence_distance_m, 0.0, 1e4);
  r.number("huber_delta_m", s.huber_delta_m, 0.0, 1e4, true);
  r.number("trimmed_fraction", s.trimmed_fraction, 0.0, 1.0, true);
  integerField(r, "normal_neighbors", s.normal_neighbors, 3, 10'000);
  r.number("source_voxel_m", s.source_voxel_m, 0.0, 1e4);
  r.number("convergence_rotation_rad", s.convergence_rotation_rad, 0.0, M_PI);
  r.number("convergence_translation_m", s.convergence_translation_m, 0.0, 1e4);
  sizeField(r, "min_correspondences", s.min_correspondences, 3, 100'000'000);
}

void bindOdometry(MapReader& r, OdometrySettings& s) {
  r.known({"icp", "map_voxel_m", "step_angle_tolerance_deg", "min_inlier_share", "candidate_iterations",
           "candidates_refined"});
  section(r, "icp", s.icp, bindIcp);
  r.number("map_voxel_m", s.map_voxel_m, 0.0, 1e4, true);
  r.number("step_angle_tolerance_deg", s.step_angle_tolerance_deg, 0.0, 180.0, true);
  r.number("min_inlier_share", s.min_inlier_share, 0.0, 1.0);
  integerField(r, "candidate_iterations", s.candidate_iterations, 1, 1'000'000);
  integerField(r, "candidates_refined", s.candidates_refined, 1, 1'000'000);
}

void bindHandEye(MapReader& r, HandEyeSettings& s) {
  r.known({"min_pair_rotation_deg", "max_pair_rotation_deg", "max_pairs", "eps_times_translation",
           "huber_rotation_deg", "huber_translation_m", "max_iterations", "min_axis_spread"});
  r.number("min_pair_rotation_deg", s.min_pair_rotation_deg, 0.0, 180.0);
  r.number("max_pair_rotation_deg", s.max_pair_rotation_deg, 0.0, 180.0, true);
  sizeField(r, "max_pairs", s.max_pairs, 2, 100'000'000);
  r.number("eps_times_translation", s.eps_times_translation, 0.0, HUGE_VAL, true);
  r.number("huber_rotation_deg", s.huber_rotation_deg, 0.0, 180.0, true);
  r.number("huber_translation_m", s.huber_translation_m, 0.0, 1e4, true);
  integerField(r, "max_iterations", s.max_iterations, 1, 1'000'000);
  r.number("min_axis_spread", s.min_axis_spread, 0.0, 1.0);
}

void bindInitialGuess(MapReader& r, InitialGuessSettings& s) {
  r.known({"odometry", "hand_eye", "overlap_keyframes", "overlap_icp", "base_map_voxel_m", "axis_search_step_deg",
           "max_rig_extent_m", "max_hand_eye_rotation_rms_deg", "normal_search_step_deg", "normal_search_keyframes",
           "normal_search_cell_deg", "normal_search_candidates", "normal_search_separation_deg",
           "overlap_max_rotation_deg", "overlap_max_translation_m", "static_search_radius_deg",
           "static_search_step_deg", "static_candidate_iterations", "static_refine_candidates",
           "static_score_distance_m"});
  section(r, "odometry", s.odometry, bindOdometry);
  section(r, "hand_eye", s.hand_eye, bindHandEye);
  integerField(r, "overlap_keyframes", s.overlap_keyframes, 1, 1'000'000);
  section(r, "overlap_icp", s.overlap_icp, bindIcp);
  r.number("base_map_voxel_m", s.base_map_voxel_m, 0.0, 1e4, true);
  r.number("axis_search_step_deg", s.axis_search_step_deg, 0.0, 180.0, true);
  r.number("max_rig_extent_m", s.max_rig_extent_m, 0.0, 1e4, true);
  r.number("max_hand_eye_rotation_rms_deg", s.max_hand_eye_rotation_rms_deg, 0.0, 180.0, true);
  r.number("normal_search_step_deg", s.normal_search_step_deg, 0.0, 180.0, true);
  integerField(r, "normal_search_keyframes", s.normal_search_keyframes, 1, 1'000'000);
  r.number("normal_search_cell_deg", s.normal_search_cell_deg, 0.0, 180.0, true);
  integerField(r, "normal_search_candidates", s.normal_search_candidates, 1, 1'000'000);
  r.number("normal_search_separation_deg", s.normal_search_separation_deg, 0.0, 180.0);
  r.number("overlap_max_rotation_deg", s.overlap_max_rotation_deg, 0.0, 180.0, true);
  r.number("overlap_max_translation_m", s.overlap_max_translation_m, 0.0, 1e4, true);
  r.number("static_search_radius_deg", s.static_search_radius_deg, 0.0, 180.0, true);
  r.number("static_search_step_deg", s.static_search_step_deg, 0.0, 180.0, true);
  integerField(r, "static_candidate_iterations", s.static_candidate_iterations, 1, 1'000'000);
  integerField(r, "static_refine_candidates", s.static_refine_candidates, 1, 1'000'000);
  r.number("static_score_distance_m", s.static_score_distance_m, 0.0, 1e4, true);
}

void bindTrajectory(MapReader& r, RigOdometrySettings& s) {
  r.known({"odometry", "min_base_inlier_share", "min_rig_inlier_share", "search_yaw_deg", "turn_direction",
           "max_pair_dt_s"});
  section(r, "odometry", s.odometry, bindOdometry);
  r.number("min_base_inlier_share", s.min_base_inlier_share, 0.0, 1.0);
  r.number("min_rig_inlier_share", s.min_rig_inlier_share, 0.0, 1.0);
  list(r, "search_yaw_deg", s.search_yaw_deg, [&](const YAML::Node& n, const std::string& path) {
    const double v = r.asNumber(n, path);
    if (v < -180.0 || v > 180.0) r.fail(n, "expected a value in [-180, 180], found " + n.Scalar(), path);
    return v;
  });
  integerField(r, "turn_direction", s.turn_direction, -1, 1);
  r.number("max_pair_dt_s", s.max_pair_dt_s, 0.0, 1e4, true);
}

void bindCovariance(MapReader& r, CovarianceSettings& s) {
  r.known({"max_stddev_rotation_deg", "max_stddev_translation_m", "relative_eigen_floor"});
  r.number("max_stddev_rotation_deg", s.max_stddev_rotation_deg, 0.0, 180.0, true);
  r.number("max_stddev_translation_m", s.max_stddev_translation_m, 0.0, 1e4, true);
  r.number("relative_eigen_floor", s.relative_eigen_floor, 0.0, 1.0);
}

Config bindConfig(const YAML::Node& root, const std::string& file, const std::string& base_dir) {
  Config c;
  c.source_path = file;
  MapReader r(root, "", file);
  if (root.IsNull()) r.fail(root, "empty config: expected at least data, base_lidar and lidars");
  r.known({"data", "base_lidar", "lidars", "capture", "keyframes", "solver", "association", "initial_guess",
           "trajectory", "covariance", "threads"});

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
  section(r, "solver", c.solver, bindSolver);
  section(r, "association", c.association, bindAssociation);
  section(r, "initial_guess", c.initial_guess, bindInitialGuess);
  section(r, "trajectory", c.trajectory, bindTrajectory);
  section(r, "covariance", c.covariance, bindCovariance);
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

// dumpConfig of the calibrate sections: block maps, `indent` spaces deep.
std::string pad(int indent) { return std::string(static_cast<std::size_t>(indent), ' '); }
std::string numList(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v[i]);
  return s + "]";
}

void dumpIcp(std::ostringstream& o, const IcpSettings& s, int in) {
  const std::string p = pad(in);
  o << p << "method: " << nameOf(s.method, kIcpMethodNames) << "\n"
    << p << "kernel: " << nameOf(s.kernel, kIcpKernelNames) << "\n"
    << p << "max_iterations: " << s.max_iterations << "\n"
    << p << "max_correspondence_distance_m: " << num(s.max_correspondence_distance_m) << "\n"
    << p << "gate_rmse_factor: " << num(s.gate_rmse_factor) << "\n"
    << p << "min_correspondence_distance_m: " << num(s.min_correspondence_distance_m) << "\n"
    << p << "huber_delta_m: " << num(s.huber_delta_m) << "\n"
    << p << "trimmed_fraction: " << num(s.trimmed_fraction) << "\n"
    << p << "normal_neighbors: " << s.normal_neighbors << "\n"
    << p << "source_voxel_m: " << num(s.source_voxel_m) << "\n"
    << p << "convergence_rotation_rad: " << num(s.convergence_rotation_rad) << "\n"
    << p << "convergence_translation_m: " << num(s.convergence_translation_m) << "\n"
    << p << "min_correspondences: " << s.min_correspondences << "\n";
}

void dumpOdometry(std::ostringstream& o, const OdometrySettings& s, int in) {
  const std::string p = pad(in);
  o << p << "icp:\n";
  dumpIcp(o, s.icp, in + 2);
  o << p << "map_voxel_m: " << num(s.map_voxel_m) << "\n"
    << p << "step_angle_tolerance_deg: " << num(s.step_angle_tolerance_deg) << "\n"
    << p << "min_inlier_share: " << num(s.min_inlier_share) << "\n"
    << p << "candidate_iterations: " << s.candidate_iterations << "\n"
    << p << "candidates_refined: " << s.candidates_refined << "\n";
}

void dumpCalibrateSections(std::ostringstream& o, const Config& c) {
  const ScheduleSettings& sv = c.solver;
  const LmSettings& lm = sv.stage.lm;
  o << "solver:\n  rounds: " << sv.rounds << "\n  stages: [";
  for (std::size_t i = 0; i < sv.stages.size(); ++i) o << (i ? ", " : "") << nameOf(sv.stages[i], kStageNames);
  o << "]\n  lm:\n    max_iterations: " << lm.max_iterations << "\n    initial_damping: " << num(lm.initial_damping)
    << "\n    damping: " << nameOf(lm.damping, kDampingNames) << "\n    diagonal_floor: " << num(lm.diagonal_floor)
    << "\n    max_damping: " << num(lm.max_damping) << "\n    step_tolerance_rad: " << num(lm.step_tolerance_rad)
    << "\n    step_tolerance_m: " << num(lm.step_tolerance_m)
    << "\n    relative_cost_tolerance: " << num(lm.relative_cost_tolerance) << "\n  robust:\n    kernel: "
    << nameOf(sv.stage.robust.kernel, kRobustNames) << "\n    scale: " << num(sv.stage.robust.scale)
    << "\n  pose_stage_max_stddev_deg: " << num(degreesOf(sv.stage.pose_stage_max_stddev_rad))
    << "\n  pose_stage_max_stddev_m: " << num(sv.stage.pose_stage_max_stddev_m) << "\n";

  const VoxelSettings& a = c.association;
  o << "association:\n  root_voxel_size_m: " << num(a.root_voxel_size_m) << "\n  max_depth: " << a.max_depth
    << "\n  plane_threshold: " << num(a.plane_threshold) << "\n  line_floor: " << num(a.line_floor)
    << "\n  outlier_sigma: " << num(a.outlier_sigma) << "\n  outlier_iterations: " << a.outlier_iterations
    << "\n  min_points: " << a.min_points << "\n  min_scans: " << a.min_scans
    << "\n  edge_features: " << (a.edge_features ? "true" : "false")
    << "\n  grid_reuse_tolerance_m: " << num(a.grid_reuse_tolerance_m) << "\n  schedule:";
  if (a.schedule.empty()) o << " []";
  o << "\n";
  for (const AssociationRound& r : a.schedule)
    o << "    - {root_voxel_size_m: " << num(r.root_voxel_size_m) << ", plane_threshold: " << num(r.plane_threshold)
      << "}\n";

  const InitialGuessSettings& g = c.initial_guess;
  const HandEyeSettings& h = g.hand_eye;
  o << "initial_guess:\n  odometry:\n";
  dumpOdometry(o, g.odometry, 4);
  o << "  hand_eye:\n    min_pair_rotation_deg: " << num(h.min_pair_rotation_deg)
    << "\n    max_pair_rotation_deg: " << num(h.max_pair_rotation_deg) << "\n    max_pairs: " << h.max_pairs
    << "\n    eps_times_translation: " << num(h.eps_times_translation)
    << "\n    huber_rotation_deg: " << num(h.huber_rotation_deg) << "\n    huber_translation_m: "
    << num(h.huber_translation_m) << "\n    max_iterations: " << h.max_iterations
    << "\n    min_axis_spread: " << num(h.min_axis_spread) << "\n  overlap_keyframes: " << g.overlap_keyframes
    << "\n  overlap_icp:\n";
  dumpIcp(o, g.overlap_icp, 4);
  o << "  base_map_voxel_m: " << num(g.base_map_voxel_m) << "\n  axis_search_step_deg: " << num(g.axis_search_step_deg)
    << "\n  max_rig_extent_m: " << num(g.max_rig_extent_m)
    << "\n  max_hand_eye_rotation_rms_deg: " << num(g.max_hand_eye_rotation_rms_deg)
    << "\n  normal_search_step_deg: " << num(g.normal_search_step_deg)
    << "\n  normal_search_keyframes: " << g.normal_search_keyframes
    << "\n  normal_search_cell_deg: " << num(g.normal_search_cell_deg)
    << "\n  normal_search_candidates: " << g.normal_search_candidates
    << "\n  normal_search_separation_deg: " << num(g.normal_search_separation_deg)
    << "\n  overlap_max_rotation_deg: " << num(g.overlap_max_rotation_deg)
    << "\n  overlap_max_translation_m: " << num(g.overlap_max_translation_m)
    << "\n  static_search_radius_deg: " << num(g.static_search_radius_deg)
    << "\n  static_search_step_deg: " << num(g.static_search_step_deg)
    << "\n  static_candidate_iterations: " << g.static_candidate_iterations
    << "\n  static_refine_candidates: " << g.static_refine_candidates
    << "\n  static_score_distance_m: " << num(g.static_score_distance_m) << "\n";

  const RigOdometrySettings& t = c.trajectory;
  o << "trajectory:\n  odometry:\n";
  dumpOdometry(o, t.odometry, 4);
  o << "  min_base_inlier_share: " << num(t.min_base_inlier_share)
    << "\n  min_rig_inlier_share: " << num(t.min_rig_inlier_share) << "\n  search_yaw_deg: " << numList(t.search_yaw_deg)
    << "\n  turn_direction: " << t.turn_direction << "\n  max_pair_dt_s: " << num(t.max_pair_dt_s) << "\n";

  o << "covariance:\n  max_stddev_rotation_deg: " << num(c.covariance.max_stddev_rotation_deg)
    << "\n  max_stddev_translation_m: " << num(c.covariance.max_stddev_translation_m)
    << "\n  relative_eigen_floor: " << num(c.covariance.relative_eigen_floor) << "\n";
}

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
  dumpCalibrateSections(o, c);
  o << "threads: " << c.threads << "\n";
  return o.str();
}

}  // namespace rigcal

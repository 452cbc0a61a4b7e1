#include "rigcal/io/results_io.h"

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "rigcal/core/error.h"
#include "rigcal/io/number_text.h"
#include "results_tree_internal.h"
#include "rigcal/io/tum_poses.h"

namespace rigcal::io {

namespace {

using Json = nlohmann::ordered_json;

void writeText(const std::string& path, const std::string& text, const char* what) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw Error(ErrorKind::kData, path, std::string("cannot write the ") + what);
}

// ---- reading -------------------------------------------------------------------------------------

struct Reader {
  std::string path;

  [[noreturn]] void fail(const YAML::Node& at, const std::string& key, const std::string& what) const {
    const int line = at.Mark().line >= 0 ? at.Mark().line + 1 : 0;
    throw Error(ErrorKind::kData, path + ":" + std::to_string(line) + ": " + key + ": " + what);
  }

  YAML::Node need(const YAML::Node& parent, const std::string& context, const std::string& key) const {
    if (!parent.IsMap()) fail(parent, context, "expected a map");
    const YAML::Node v = parent[key];
    if (!v) fail(parent, join(context, key), "missing");
    return v;
  }

  static std::string join(const std::string& context, const std::string& key) {
    return context.empty() ? key : context + "." + key;
  }

  template <typename T>
  T as(const YAML::Node& v, const std::string& key, const char* expected) const {
    try {
      if (!v.IsScalar()) throw YAML::Exception(v.Mark(), "not a scalar");
      return v.as<T>();
    } catch (const YAML::Exception&) {
      fail(v, key, std::string("expected ") + expected + ", found '" + YAML::Dump(v) + "'");
    }
  }

  template <typename T>
  T get(const YAML::Node& parent, const std::string& context, const std::string& key, const char* expected) const {
    return as<T>(need(parent, context, key), join(context, key), expected);
  }

  template <typename T>
  T getOr(const YAML::Node& parent, const std::string& context, const std::string& key, const char* expected,
          T fallback) const {
    if (!parent.IsMap() || !parent[key]) return fallback;
    return get<T>(parent, context, key, expected);
  }

  std::vector<double> numbers(const YAML::Node& v, const std::string& key, std::size_t size) const {
    if (!v.IsSequence()) fail(v, key, "expected a list of numbers, found '" + YAML::Dump(v) + "'");
    if (size && v.size() != size) {
      fail(v, key, "expected " + std::to_string(size) + " numbers, found " + std::to_string(v.size()));
    }
    std::vector<double> out;
    for (const YAML::Node& e : v) out.push_back(as<double>(e, key, "a number"));
    return out;
  }

  template <int R, int C>
  Eigen::Matrix<double, R, C> matrix(const YAML::Node& v, const std::string& key) const {
    if (!v.IsSequence() || v.size() != R) fail(v, key, "expected " + std::to_string(R) + " rows");
    Eigen::Matrix<double, R, C> m;
    for (int r = 0; r < R; ++r) {
      const std::vector<double> row = numbers(v[r], key + "[" + std::to_string(r) + "]", C);
      for (int c = 0; c < C; ++c) m(r, c) = row[c];
    }
    return m;
  }

  SE3 transform(const YAML::Node& v, const std::string& key) const {
    const Mat4 m = matrix<4, 4>(v, key);
    const Mat3 R = m.topLeftCorner<3, 3>();
    if ((R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-6 || R.determinant() < 0 ||
        (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-12) {
      fail(v, key, "expected a rigid 4x4 transform (orthonormal rotation, last row 0 0 0 1)");
    }
    return makeSE3(R, m.topRightCorner<3, 1>());
  }

  // A transform block: the 4x4 plus its translation_m / quaternion_xyzw / rpy_deg restatements,
  // which must agree with it (a hand edit of one but not the other is an error, not a guess).
  SE3 checkedTransform(const YAML::Node& n, const std::string& ctx, const std::string& matrix_key) const {
    const SE3 T = transform(need(n, ctx, matrix_key), join(ctx, matrix_key));
    const YAML::Node t_node = need(n, ctx, "translation_m");
    const std::vector<double> t = numbers(t_node, join(ctx, "translation_m"), 3);
    if ((Vec3(t[0], t[1], t[2]) - T.translation()).norm() > 1e-6) {
      fail(t_node, join(ctx, "translation_m"), "disagrees with " + matrix_key);
    }
    const YAML::Node q_node = need(n, ctx, "quaternion_xyzw");
    const std::vector<double> q = numbers(q_node, join(ctx, "quaternion_xyzw"), 4);
    const Eigen::Quaterniond qe(q[3], q[0], q[1], q[2]);
    if (std::abs(qe.norm() - 1.0) > 1e-6 ||
        rotationDistance(T, makeSE3(qe.normalized().toRotationMatrix(), Vec3::Zero())) > 1e-6) {
      fail(q_node, join(ctx, "quaternion_xyzw"), "disagrees with " + matrix_key);
    }
    numbers(need(n, ctx, "rpy_deg"), join(ctx, "rpy_deg"), 3);
    return T;
  }

  std::vector<std::string> strings(const YAML::Node& v, const std::string& key) const {
    if (!v.IsSequence()) fail(v, key, "expected a list of strings");
    std::vector<std::string> out;
    for (const YAML::Node& e : v) out.push_back(as<std::string>(e, key, "a string"));
    return out;
  }
};

CalibrationStatus parseStatus(const Reader& rd, const YAML::Node& root) {
  const YAML::Node v = rd.need(root, "", "status");
  const std::string s = rd.as<std::string>(v, "status", "a string");
  for (CalibrationStatus c : {CalibrationStatus::kOk, CalibrationStatus::kDegenerate, CalibrationStatus::kNotConverged}) {
    if (s == toString(c)) return c;
  }
  rd.fail(v, "status", "expected ok | degenerate | not_converged, found '" + s + "'");
}

LidarResult readLidar(const Reader& rd, const std::string& name, const YAML::Node& n) {
  const std::string ctx = "lidars." + name;
  if (!n.IsMap()) rd.fail(n, ctx, "expected a map");
  LidarResult l;
  l.name = name;
  l.T_base_lidar = rd.checkedTransform(n, ctx, "T_base_lidar");
  l.covariance = rd.matrix<6, 6>(rd.need(n, ctx, "covariance"), ctx + ".covariance");
  rd.numbers(rd.need(n, ctx, "stddev_rotation_deg"), ctx + ".stddev_rotation_deg", 3);
  rd.numbers(rd.need(n, ctx, "stddev_translation_m"), ctx + ".stddev_translation_m", 3);
  const YAML::Node obs = rd.need(n, ctx, "observability");
  const std::string octx = ctx + ".observability";
  const std::vector<double> w = rd.numbers(rd.need(obs, octx, "weakest_direction"), octx + ".weakest_direction", 6);
  l.observability.weakest_direction = Eigen::Map<const Vec6>(w.data());
  l.observability.weakest_stddev = rd.get<double>(obs, octx, "weakest_stddev", "a number");
  l.observability.ok = rd.get<bool>(obs, octx, "ok", "true or false");
  l.observability.weakest_is_rotation = rd.getOr<bool>(obs, octx, "weakest_is_rotation", "true or false", false);
  l.observability.description = rd.getOr<std::string>(obs, octx, "description", "a string", "");
  l.residual_rms_m = rd.get<double>(n, ctx, "residual_rms_m", "a number");
  l.features = rd.get<int>(n, ctx, "features", "an integer");
  l.residual_rms_m_before = rd.getOr<double>(n, ctx, "residual_rms_m_before", "a number", 0.0);
  l.noise_sigma_m = rd.getOr<double>(n, ctx, "noise_sigma_m", "a number", 0.0);
  l.noise_estimated = rd.getOr<bool>(n, ctx, "noise_estimated", "true or false", false);
  l.points = rd.getOr<std::int64_t>(n, ctx, "points", "an integer", 0);
  l.scans = rd.getOr<int>(n, ctx, "scans", "an integer", 0);
  l.T_base_lidar_initial = n["T_base_lidar_initial"]
                               ? rd.transform(n["T_base_lidar_initial"], ctx + ".T_base_lidar_initial")
                               : l.T_base_lidar;
  if (n["covariance_laplace"]) {
    l.covariance_laplace = rd.matrix<6, 6>(n["covariance_laplace"], ctx + ".covariance_laplace");
  }
  if (const YAML::Node terms = n["covariance_terms"]) {
    const std::pair<const char*, Mat6*> named[] = {{"point_noise", &l.covariance_point_noise},
                                                   {"jackknife", &l.covariance_jackknife},
                                                   {"association", &l.covariance_association},
                                                   {"consider", &l.covariance_consider}};
    for (const auto& [key, m] : named) {
      const std::string tctx = ctx + ".covariance_terms." + key;
      if (terms[key]) *m = rd.matrix<6, 6>(rd.need(terms[key], tctx, "covariance"), tctx + ".covariance");
    }
  }
  l.limited_by = rd.getOr<std::string>(n, ctx, "limited_by", "a string", "");
  return l;
}

LidarPairResult readPair(const Reader& rd, const YAML::Node& n, std::size_t index) {
  const std::string ctx = "pairs[" + std::to_string(index) + "]";
  if (!n.IsMap()) rd.fail(n, ctx, "expected a map");
  LidarPairResult p;
  p.a = rd.get<std::string>(n, ctx, "a", "a lidar name");
  p.b = rd.get<std::string>(n, ctx, "b", "a lidar name");
  p.T_a_b = rd.checkedTransform(n, ctx, "T_a_b");
  p.covariance = rd.matrix<6, 6>(rd.need(n, ctx, "covariance"), ctx + ".covariance");
  p.shared_features = rd.getOr<int>(n, ctx, "shared_features", "an integer", 0);
  return p;
}

void readQuality(const Reader& rd, const YAML::Node& q, CalibrationResult* r) {
  const YAML::Node thick = rd.need(q, "quality", "map_thickness_m");
  r->map_thickness_m_before = rd.get<double>(thick, "quality.map_thickness_m", "before", "a number");
  r->map_thickness_m_after = rd.get<double>(thick, "quality.map_thickness_m", "after", "a number");
  const YAML::Node cost = rd.need(q, "quality", "cost");
  r->cost_initial = rd.get<double>(cost, "quality.cost", "initial", "a number");
  r->cost_final = rd.get<double>(cost, "quality.cost", "final", "a number");
  r->iterations = rd.get<int>(q, "quality", "iterations", "an integer");
  const YAML::Node rt = rd.need(q, "quality", "runtime_s");
  if (!rt.IsMap()) rd.fail(rt, "quality.runtime_s", "expected a map stage: seconds");
  for (const auto& kv : rt) {
    const std::string stage = kv.first.as<std::string>();
    r->runtime.push_back({stage, rd.as<double>(kv.second, "quality.runtime_s." + stage, "a number")});
  }
  r->warnings = rd.strings(rd.need(q, "quality", "warnings"), "quality.warnings");
}

// The optional `map` section (map quality per set of extrinsics).
void readMap(const Reader& rd, const YAML::Node& m, CalibrationResult* r) {
  if (!m) return;
  if (!m.IsMap()) rd.fail(m, "map", "expected a map");
  r->map.plane_voxel_m = rd.get<double>(m, "map", "plane_voxel_m", "a number [m]");
  r->map.cell_m = rd.get<double>(m, "map", "cell_m", "a number [m]");
  r->map.reference = rd.getOr<std::string>(m, "map", "reference_file", "a string", "");
  for (const char* label : {"result", "initial", "reference"}) {
    const YAML::Node e = m[label];
    if (!e) continue;
    const std::string ctx = std::string("map.") + label;
    MapQuality q;
    q.extrinsics = label;
    q.planes = rd.get<int>(e, ctx, "planes", "an integer");
    q.median_thickness_m = rd.get<double>(e, ctx, "median_thickness_m", "a number [m]");
    q.rms_thickness_m = rd.get<double>(e, ctx, "rms_thickness_m", "a number [m]");
    q.occupied_cells = rd.get<std::int64_t>(e, ctx, "occupied_cells", "an integer");
    r->map.entries.push_back(q);
  }
}

void readDetails(const Reader& rd, const YAML::Node& d, CalibrationResult* r) {
  if (!d) return;
  if (!d.IsMap()) rd.fail(d, "details", "expected a map");
  if (d["keyframe_stamps_ns"]) {
    const YAML::Node s = d["keyframe_stamps_ns"];
    if (!s.IsSequence()) rd.fail(s, "details.keyframe_stamps_ns", "expected a list of integers");
    for (const YAML::Node& e : s) {
      r->keyframe_stamps_ns.push_back(rd.as<std::int64_t>(e, "details.keyframe_stamps_ns", "an integer [ns]"));
    }
  }
  if (d["history"]) {
    const YAML::Node h = d["history"];
    if (!h.IsSequence()) rd.fail(h, "details.history", "expected a list");
    for (std::size_t i = 0; i < h.size(); ++i) {
      const std::string ctx = "details.history[" + std::to_string(i) + "]";
      StageHistory s;
      s.name = rd.get<std::string>(h[i], ctx, "stage", "a string");
      s.iterations = rd.get<int>(h[i], ctx, "iterations", "an integer");
      s.termination = rd.getOr<std::string>(h[i], ctx, "termination", "a string", "");
      s.cost = rd.numbers(rd.need(h[i], ctx, "cost"), ctx + ".cost", 0);
      r->history.push_back(s);
    }
  }
  if (d["covisibility"]) {
    const YAML::Node c = d["covisibility"];
    const std::vector<std::string> names = rd.strings(rd.need(c, "details.covisibility", "lidars"),
                                                      "details.covisibility.lidars");
    const YAML::Node f = rd.need(c, "details.covisibility", "features");
    const auto n = static_cast<int>(names.size());
    if (!f.IsSequence() || static_cast<int>(f.size()) != n) {
      rd.fail(f, "details.covisibility.features", "expected " + std::to_string(n) + " rows");
    }
    r->covisibility.resize(n, n);
    for (int i = 0; i < n; ++i) {
      const std::vector<double> row = rd.numbers(f[i], "details.covisibility.features", n);
      for (int j = 0; j < n; ++j) r->covisibility(i, j) = static_cast<int>(std::lround(row[j]));
    }
  }
  if (d["thickness_m"]) {
    const YAML::Node t = d["thickness_m"];
    r->thickness_before_m = rd.numbers(rd.need(t, "details.thickness_m", "before"), "details.thickness_m.before", 0);
    r->thickness_after_m = rd.numbers(rd.need(t, "details.thickness_m", "after"), "details.thickness_m.after", 0);
  }
  if (d["config"]) {
    const YAML::Node c = d["config"];
    if (!c.IsMap()) rd.fail(c, "details.config", "expected a map key: value");
    for (const auto& kv : c) {
      const std::string key = kv.first.as<std::string>();
      r->config_echo[key] = rd.as<std::string>(kv.second, "details.config." + key, "a string");
    }
  }
}

}  // namespace

Vec3 stddevRotationDeg(const Mat6& covariance) {
  return covariance.diagonal().head<3>().cwiseSqrt() * (180.0 / M_PI);
}

Vec3 stddevTranslationM(const Mat6& covariance) { return covariance.diagonal().tail<3>().cwiseSqrt(); }

std::string resultsYamlText(const CalibrationResult& result) {
  return "# rigcal calibration results; every key, unit and convention: docs/output-format.md\n" +
         yamlFromTree(resultsTree(result));
}

std::string resultsJsonText(const CalibrationResult& result) {
  return jsonFromTree(resultsTree(result));
}

void writeResultsYaml(const std::string& path, const CalibrationResult& result) {
  writeText(path, resultsYamlText(result), "results YAML");
}

void writeResultsJson(const std::string& path, const CalibrationResult& result) {
  writeText(path, resultsJsonText(result), "results JSON");
}

void writePosesTum(const std::string& path, const CalibrationResult& result) {
  if (result.keyframe_stamps_ns.size() != result.T_W_B.size()) {
    throw Error(ErrorKind::kData, path,
                "cannot write poses: " + std::to_string(result.keyframe_stamps_ns.size()) + " keyframe stamps but " +
                    std::to_string(result.T_W_B.size()) + " poses");
  }
  std::vector<StampedPose> poses;
  for (std::size_t j = 0; j < result.T_W_B.size(); ++j) poses.push_back({result.keyframe_stamps_ns[j], result.T_W_B[j]});
  writeTumPoses(path, poses);
}

std::vector<std::string> writeResultFiles(const CalibrationResult& result, const std::string& out_dir) {
  const std::filesystem::path dir(out_dir);
  std::vector<std::string> written;
  const std::string yaml = (dir / "results.yaml").string();
  writeResultsYaml(yaml, result);
  written.push_back(yaml);
  const std::string json = (dir / "results.json").string();
  writeResultsJson(json, result);
  written.push_back(json);
  if (!result.T_W_B.empty()) {
    const std::string poses = (dir / "poses.txt").string();
    writePosesTum(poses, result);
    written.push_back(poses);
  }
  return written;
}

CalibrationResult readResults(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw Error(ErrorKind::kData, path, "no such results file");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw Error(ErrorKind::kData, path + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  const Reader rd{path};
  if (!root.IsMap()) rd.fail(root, "(top level)", "expected a map");
  CalibrationResult r;
  r.rigcal_version = rd.get<std::string>(root, "", "rigcal_version", "a string");
  r.status = parseStatus(rd, root);
  r.base_lidar = rd.get<std::string>(root, "", "base_lidar", "a lidar name");
  rd.get<std::string>(root, "", "frame_convention", "a string");
  rd.get<std::string>(root, "", "covariance_convention", "a string");
  const YAML::Node lidars = rd.need(root, "", "lidars");
  if (!lidars.IsMap() || lidars.size() == 0) rd.fail(lidars, "lidars", "expected a map lidar name: result");
  for (const auto& kv : lidars) r.lidars.push_back(readLidar(rd, kv.first.as<std::string>(), kv.second));
  bool base_found = false;
  for (const LidarResult& l : r.lidars) base_found = base_found || l.name == r.base_lidar;
  if (!base_found) rd.fail(root["base_lidar"], "base_lidar", "'" + r.base_lidar + "' is not among lidars");
  if (root["pairs"]) {
    const YAML::Node pairs = root["pairs"];
    if (!pairs.IsSequence()) rd.fail(pairs, "pairs", "expected a list");
    for (std::size_t i = 0; i < pairs.size(); ++i) r.pairs.push_back(readPair(rd, pairs[i], i));
  }
  readQuality(rd, rd.need(root, "", "quality"), &r);
  readMap(rd, root["map"], &r);
  readDetails(rd, root["details"], &r);

  const std::filesystem::path poses = std::filesystem::path(path).parent_path() / "poses.txt";
  if (std::filesystem::is_regular_file(poses)) {
    const std::vector<StampedPose> stamped = readTumPoses(poses.string());
    std::vector<std::int64_t> stamps;
    for (const StampedPose& p : stamped) {
      r.T_W_B.push_back(p.T_W_B);
      stamps.push_back(p.stamp_ns);
    }
    if (!r.keyframe_stamps_ns.empty() && r.keyframe_stamps_ns != stamps) {
      throw Error(ErrorKind::kData, poses.string(), "stamps differ from details.keyframe_stamps_ns of " + path);
    }
    r.keyframe_stamps_ns = stamps;
  }
  return r;
}

}  // namespace rigcal::io

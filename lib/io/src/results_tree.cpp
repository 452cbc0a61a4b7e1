#include <cmath>

#include "rigcal/io/number_text.h"
#include "rigcal/io/results_io.h"
#include "results_tree_internal.h"

namespace rigcal::io {

namespace {

using Json = nlohmann::ordered_json;
constexpr double kRadToDeg = 180.0 / M_PI;
constexpr std::size_t kFlowWidth = 100;  // wrap long flow lists after this many characters

template <typename Derived>
Json list(const Eigen::MatrixBase<Derived>& v) {
  Json j = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) j.push_back(static_cast<double>(v(i)));
  return j;
}

template <typename Derived>
Json rows(const Eigen::MatrixBase<Derived>& m) {
  Json j = Json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) j.push_back(list(m.row(r)));
  return j;
}

Json doubles(const std::vector<double>& v) {
  Json j = Json::array();
  for (const double x : v) j.push_back(x);
  return j;
}

/// Unit quaternion [qx qy qz qw] of R with qw >= 0.
Eigen::Vector4d quaternionXyzw(const Mat3& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return {q.x(), q.y(), q.z(), q.w()};
}

/// The 4x4, translation, quaternion and rpy of one transform, under `matrix_key`.
void putTransform(Json& j, const char* matrix_key, const SE3& T) {
  j[matrix_key] = rows(T.matrix());
  j["translation_m"] = list(T.translation());
  j["quaternion_xyzw"] = list(quaternionXyzw(T.rotation()));
  j["rpy_deg"] = list(rpyFromRotation(T.rotation()) * kRadToDeg);  // intrinsic Z-Y-X
}

void putCovariance(Json& j, const Mat6& covariance) {
  j["covariance"] = rows(covariance);
  j["stddev_rotation_deg"] = list(stddevRotationDeg(covariance));
  j["stddev_translation_m"] = list(stddevTranslationM(covariance));
}

Json lidarTree(const LidarResult& l) {
  Json j = Json::object();
  putTransform(j, "T_base_lidar", l.T_base_lidar);
  putCovariance(j, l.covariance);
  j["observability"] = {{"weakest_direction", list(l.observability.weakest_direction)},
                        {"weakest_stddev", l.observability.weakest_stddev},
                        {"ok", l.observability.ok},
                        {"weakest_is_rotation", l.observability.weakest_is_rotation},
                        {"description", l.observability.description}};
  j["residual_rms_m"] = l.residual_rms_m;
  j["features"] = l.features;
  // rigcal's additions after the contract keys.
  j["residual_rms_m_before"] = l.residual_rms_m_before;
  j["noise_sigma_m"] = l.noise_sigma_m;
  j["noise_estimated"] = l.noise_estimated;
  j["points"] = l.points;
  j["scans"] = l.scans;
  j["T_base_lidar_initial"] = rows(l.T_base_lidar_initial.matrix());
  j["covariance_laplace"] = rows(l.covariance_laplace);
  // The terms of the reported covariance (docs/output-format.md "Covariance terms").
  Json terms = Json::object();
  const std::pair<const char*, const Mat6*> named[] = {{"point_noise", &l.covariance_point_noise},
                                                       {"jackknife", &l.covariance_jackknife},
                                                       {"association", &l.covariance_association},
                                                       {"consider", &l.covariance_consider}};
  for (const auto& [key, m] : named) {
    Json t = Json::object();
    putCovariance(t, *m);
    terms[key] = t;
  }
  j["covariance_terms"] = terms;
  j["limited_by"] = l.limited_by;
  return j;
}

Json pairTree(const LidarPairResult& p) {
  Json j = Json::object();
  j["a"] = p.a;
  j["b"] = p.b;
  putTransform(j, "T_a_b", p.T_a_b);
  putCovariance(j, p.covariance);
  j["shared_features"] = p.shared_features;
  return j;
}

Json qualityTree(const CalibrationResult& r) {
  Json runtime = Json::object();
  for (const StageTiming& s : r.runtime) {
    std::string name = s.name;
    for (int k = 2; runtime.contains(name); ++k) name = s.name + " (" + std::to_string(k) + ")";
    runtime[name] = s.seconds;
  }
  Json warnings = Json::array();
  for (const std::string& w : r.warnings) warnings.push_back(w);
  return {{"map_thickness_m", {{"before", r.map_thickness_m_before}, {"after", r.map_thickness_m_after}}},
          {"cost", {{"initial", r.cost_initial}, {"final", r.cost_final}}},
          {"iterations", r.iterations},
          {"runtime_s", runtime},
          {"warnings", warnings}};
}

Json mapTree(const MapQualityReport& m) {
  Json j = Json::object();
  j["convention"] =
      "merged map of every point on the result's poses, with each entry's extrinsics: planes = cubes of "
      "plane_voxel_m where two or more lidars put min. 10 points each and all points form a plane; "
      "thickness = RMS point-to-plane distance per plane; occupied_cells = cubes of cell_m holding a point";
  j["plane_voxel_m"] = m.plane_voxel_m;
  j["cell_m"] = m.cell_m;
  if (!m.reference.empty()) j["reference_file"] = m.reference;
  for (const MapQuality& e : m.entries) {
    j[e.extrinsics] = {{"planes", e.planes},
                       {"median_thickness_m", e.median_thickness_m},
                       {"rms_thickness_m", e.rms_thickness_m},
                       {"occupied_cells", e.occupied_cells}};
  }
  return j;
}

Json detailsTree(const CalibrationResult& r) {
  Json d = Json::object();
  d["keyframe_stamps_ns"] = r.keyframe_stamps_ns;
  Json history = Json::array();
  for (const StageHistory& h : r.history) {
    history.push_back({{"stage", h.name}, {"iterations", h.iterations}, {"termination", h.termination},
                       {"cost", doubles(h.cost)}});
  }
  d["history"] = history;
  Json names = Json::array();
  for (const LidarResult& l : r.lidars) names.push_back(l.name);
  Json covis = Json::array();
  for (Eigen::Index i = 0; i < r.covisibility.rows(); ++i) {
    Json row = Json::array();
    for (Eigen::Index k = 0; k < r.covisibility.cols(); ++k) row.push_back(r.covisibility(i, k));
    covis.push_back(row);
  }
  if (r.covisibility.rows() == static_cast<Eigen::Index>(r.lidars.size())) {
    d["covisibility"] = {{"lidars", names}, {"features", covis}};
  }
  d["thickness_m"] = {{"before", doubles(r.thickness_before_m)}, {"after", doubles(r.thickness_after_m)}};
  Json config = Json::object();
  for (const auto& [key, value] : r.config_echo) config[key] = value;
  d["config"] = config;
  return d;
}

// ---- YAML emitter --------------------------------------------------------------------------------

std::string scalarText(const Json& v) {
  if (v.is_string()) return yamlKey(v.get<std::string>());
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_null()) return "null";
  if (v.is_number_integer()) return std::to_string(v.get<std::int64_t>());
  if (v.is_number_unsigned()) return std::to_string(v.get<std::uint64_t>());
  return numberText(v.get<double>());
}

bool allScalars(const Json& a) {
  for (const Json& e : a) {
    if (e.is_structured()) return false;
  }
  return true;
}

bool isMatrix(const Json& a) {
  for (const Json& e : a) {
    if (!e.is_array() || !allScalars(e)) return false;
  }
  return true;
}

/// [a, b, c] on one line, wrapped onto continuation lines indented by `indent` when long (indent < 0:
/// never wrapped, for matrix rows).
std::string flow(const Json& a, int indent) {
  std::string out = "[";
  std::size_t line_start = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    std::string item = scalarText(a[i]);
    if (i + 1 < a.size()) item += ",";
    if (i > 0) {
      if (indent >= 0 && out.size() - line_start + item.size() > kFlowWidth) {
        out += "\n" + std::string(indent, ' ');
        line_start = out.size() - indent;
      } else {
        out += " ";
      }
    }
    out += item;
  }
  return out + "]";
}

void emitMap(std::string& out, const Json& map, int indent);

void emitValue(std::string& out, const Json& v, int indent) {
  const std::string pad(indent, ' ');
  if (!v.is_structured()) {
    out += " " + scalarText(v) + "\n";
  } else if (v.empty()) {
    out += v.is_array() ? " []\n" : " {}\n";
  } else if (v.is_object()) {
    out += "\n";
    emitMap(out, v, indent + 2);
  } else if (allScalars(v)) {
    out += " " + flow(v, indent + 4) + "\n";
  } else if (isMatrix(v)) {
    out += "\n";
    for (const Json& row : v) out += pad + "  - " + flow(row, -1) + "\n";
  } else {
    out += "\n";
    for (const Json& item : v) {
      std::string block;
      if (item.is_object() && !item.empty()) {
        emitMap(block, item, indent + 4);
        block.replace(0, indent + 4, pad + "  - ");
      } else {
        block = pad + "  -";
        emitValue(block, item, indent + 4);
      }
      out += block;
    }
  }
}

void emitMap(std::string& out, const Json& map, int indent) {
  for (const auto& [key, value] : map.items()) {
    out += std::string(indent, ' ') + yamlKey(key) + ":";
    emitValue(out, value, indent);
  }
}

}  // namespace

nlohmann::ordered_json resultsTree(const CalibrationResult& r) {
  Json j = Json::object();
  j["rigcal_version"] = r.rigcal_version;
  j["status"] = toString(r.status);
  j["base_lidar"] = r.base_lidar;
  j["frame_convention"] = kFrameConvention;
  j["covariance_convention"] = kCovarianceConvention;
  Json lidars = Json::object();
  for (const LidarResult& l : r.lidars) lidars[l.name] = lidarTree(l);
  j["lidars"] = lidars;
  j["pairs_convention"] =
      "T_a_b = T_base_a^-1 T_base_b maps points from lidar b into lidar a; its covariance as "
      "covariance_convention but in frame a";
  Json pairs = Json::array();
  for (const LidarPairResult& p : r.pairs) pairs.push_back(pairTree(p));
  j["pairs"] = pairs;
  j["quality"] = qualityTree(r);
  if (!r.map.entries.empty()) j["map"] = mapTree(r.map);
  j["details"] = detailsTree(r);
  return j;
}

std::string yamlFromTree(const nlohmann::ordered_json& tree) {
  std::string out;
  emitMap(out, tree, 0);
  return out;
}

std::string jsonFromTree(const nlohmann::ordered_json& tree) { return tree.dump(2) + "\n"; }

}  // namespace rigcal::io

// The tables and sentences report.txt and report.html share (io/report_internal.h).
#include <algorithm>
#include <cmath>

#include "rigcal/io/number_text.h"
#include "report_internal.h"

namespace rigcal::io::report {

namespace {

std::string mm(double m, int decimals = 2) { return fixedText(m * 1000.0, decimals); }

std::string triple(const Vec3& v, int decimals, double scale = 1.0) {
  return fixedText(v.x() * scale, decimals) + ", " + fixedText(v.y() * scale, decimals) + ", " +
         fixedText(v.z() * scale, decimals);
}

std::string percentChange(double before, double after) {
  if (!(before > 0)) return "-";
  return fixedText(100.0 * (after - before) / before, 0) + " %";
}

}  // namespace

std::string pm(double value, double sigma, int decimals) {
  return fixedText(value, decimals) + " +- " + fixedText(sigma, decimals);
}

Table summaryTable(const CalibrationResult& r) {
  Table t;
  t.header = {"lidar", "x, y, z [m]", "roll, pitch, yaw [deg]", "1-sigma rot x,y,z [deg]", "1-sigma x,y,z [mm]",
              "vs initial [deg | mm]", "RMS [mm] before -> after", "features", "observable"};
  for (const LidarResult& l : r.lidars) {
    const bool base = l.name == r.base_lidar;
    const TransformView v = viewOf(l.T_base_lidar, l.covariance);
    const Change c = changeOf(l);
    t.rows.push_back({l.name + (base ? " (base)" : ""), triple(l.T_base_lidar.translation(), 4),
                      triple(v.rpy_deg, 3), base ? "fixed (gauge)" : triple(v.sigma_rotation_deg, 3),
                      base ? "fixed (gauge)" : triple(v.sigma_translation_m, 1, 1000.0),
                      base ? "-" : fixedText(c.angle_deg, 3) + " | " + fixedText(c.distance_mm, 1),
                      mm(l.residual_rms_m_before) + " -> " + mm(l.residual_rms_m), std::to_string(l.features),
                      l.observability.ok ? "ok" : "WEAK"});
  }
  return t;
}

Table residualTable(const CalibrationResult& r) {
  Table t;
  t.header = {"lidar", "residual RMS before [mm]", "after [mm]", "change", "noise sigma [mm]", "points", "scans"};
  for (const LidarResult& l : r.lidars) {
    t.rows.push_back({l.name, mm(l.residual_rms_m_before), mm(l.residual_rms_m),
                      percentChange(l.residual_rms_m_before, l.residual_rms_m),
                      mm(l.noise_sigma_m) + (l.noise_estimated ? " (estimated)" : " (given)"),
                      std::to_string(l.points), std::to_string(l.scans)});
  }
  return t;
}

Table thicknessTable(const CalibrationResult& r) {
  Table t;
  t.header = {"per-feature RMS thickness", "features", "RMS [mm]", "mean [mm]", "median [mm]", "p90 [mm]", "p99 [mm]",
              "max [mm]"};
  for (const auto& [name, values] : {std::pair<const char*, const std::vector<double>*>{"before", &r.thickness_before_m},
                                     {"after", &r.thickness_after_m}}) {
    const Stats s = statsOf(*values);
    t.rows.push_back({name, std::to_string(s.count), mm(s.rms), mm(s.mean), mm(s.median), mm(s.p90), mm(s.p99),
                      mm(s.max)});
  }
  return t;
}

Table mapTable(const CalibrationResult& r) {
  Table t;
  t.header = {"extrinsics (on the result's poses)", "shared planes", "median thickness [mm]", "RMS thickness [mm]",
              "occupied cells"};
  for (const MapQuality& e : r.map.entries)
    t.rows.push_back({e.extrinsics, std::to_string(e.planes), mm(e.median_thickness_m), mm(e.rms_thickness_m),
                      std::to_string(e.occupied_cells)});
  return t;
}

Table covisibilityTable(const CalibrationResult& r) {
  Table t;
  t.header = {"features shared"};
  for (const LidarResult& l : r.lidars) t.header.push_back(l.name);
  const auto n = static_cast<Eigen::Index>(r.lidars.size());
  if (r.covisibility.rows() != n || r.covisibility.cols() != n) return t;
  for (Eigen::Index i = 0; i < n; ++i) {
    std::vector<std::string> row = {r.lidars[static_cast<std::size_t>(i)].name};
    for (Eigen::Index k = 0; k < n; ++k) row.push_back(std::to_string(r.covisibility(i, k)));
    t.rows.push_back(row);
  }
  return t;
}

Table runtimeTable(const CalibrationResult& r) {
  Table t;
  t.header = {"stage", "time [s]", "share"};
  const double total = totalSeconds(r.runtime);
  for (const StageTiming& s : r.runtime) {
    t.rows.push_back({s.tableName(), fixedText(s.seconds, 3), total > 0 ? fixedText(100.0 * s.seconds / total, 0) + " %" : "-"});
  }
  t.rows.push_back({"total", fixedText(total, 3), ""});
  return t;
}

Table planesTable(const std::vector<SharedPlane>& planes) {
  Table t;
  t.header = {"plane", "centre x, y, z [m]", "normal", "lidars", "RMS thickness before [mm]", "after [mm]"};
  for (std::size_t k = 0; k < planes.size(); ++k) {
    const SharedPlane& p = planes[k];
    std::string lidars;
    for (const std::string& n : p.lidars) lidars += (lidars.empty() ? "" : ", ") + n;
    t.rows.push_back({std::to_string(k + 1), triple(p.centre_W, 2), triple(p.normal_W, 2), lidars,
                      mm(p.thickness_before_m), mm(p.thickness_after_m)});
  }
  return t;
}

Table pairsTable(const CalibrationResult& r) {
  Table t;
  t.header = {"T_a_b (a <- b)", "translation x, y, z [m]", "1-sigma [mm]", "roll, pitch, yaw [deg]", "1-sigma [deg]",
              "shared features"};
  for (const LidarPairResult& p : r.pairs) {
    const TransformView v = viewOf(p.T_a_b, p.covariance);
    t.rows.push_back({p.a + " <- " + p.b, triple(p.T_a_b.translation(), 4), triple(v.sigma_translation_m, 1, 1000.0),
                      triple(v.rpy_deg, 3), triple(v.sigma_rotation_deg, 3), std::to_string(p.shared_features)});
  }
  return t;
}

std::string conventionWords(const CalibrationResult& r, const LidarResult& l) {
  return "T_base_lidar maps points from the frame of lidar '" + l.name + "' into the frame of the base lidar '" +
         r.base_lidar + "' (p_" + r.base_lidar + " = T * p_" + l.name +
         "). Angles are intrinsic Z-Y-X roll, pitch, yaw: R = Rz(yaw) Ry(pitch) Rx(roll). The +- values are "
         "1-sigma of a perturbation applied on the left, in the base frame: rotation about the base axes, "
         "translation along them. The inverse T_lidar_base maps base points into the lidar; its +- are in the "
         "lidar frame.";
}

std::string uncertaintyWords(const LidarResult& l) {
  if (l.limited_by.empty()) return "";
  auto sig = [](const Mat6& m) {
    return fixedText(std::sqrt(std::max(0.0, m.diagonal().head<3>().maxCoeff())) * 180.0 / M_PI, 4) + " deg / " +
           fixedText(std::sqrt(std::max(0.0, m.diagonal().tail<3>().maxCoeff())) * 1000.0, 2) + " mm";
  };
  return "limited by " + l.limited_by + " (largest 1-sigma: point noise " + sig(l.covariance_point_noise) +
         ", scan-to-scan (jackknife) " + sig(l.covariance_jackknife) + ", association " +
         sig(l.covariance_association) + ", sensor intrinsics (consider) " + sig(l.covariance_consider) +
         "; reported " + sig(l.covariance) + ")";
}

std::string observabilityWords(const LidarResult& l) {
  const Observability& o = l.observability;
  std::string words = o.description;
  if (words.empty()) {
    Eigen::Index k = 0;
    o.weakest_direction.cwiseAbs().maxCoeff(&k);
    static const char* const kAxis[] = {"x", "y", "z"};
    const bool rotation = k < 3;
    const double share = o.weakest_direction.norm() > 0 ? std::abs(o.weakest_direction(k)) / o.weakest_direction.norm() : 0;
    words = std::string("weakest direction: mostly ") + (rotation ? "rotation about " : "translation along ") +
            kAxis[k % 3] + " (" + fixedText(100.0 * share * share, 0) + " % of it), constrained to +-" +
            (o.weakest_is_rotation ? fixedText(o.weakest_stddev * 180.0 / M_PI, 3) + " deg"
                                   : fixedText(o.weakest_stddev * 1000.0, 1) + " mm");
  }
  return words + (o.ok ? "; every 1-sigma within the configured limits." : "; EXCEEDS the configured limits: "
                                                                           "this extrinsic is not trustworthy.");
}

}  // namespace rigcal::io::report

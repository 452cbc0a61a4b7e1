// OUT/report.txt (io/report.h reportText): the summary table first, then the details.
#include <algorithm>
#include <sstream>

#include "rigcal/io/number_text.h"
#include "report_internal.h"

namespace rigcal::io {

namespace {

using report::Table;

std::string aligned(const Table& t, const std::string& indent = "  ") {
  std::vector<std::size_t> width(t.header.size(), 0);
  for (std::size_t c = 0; c < t.header.size(); ++c) width[c] = t.header[c].size();
  for (const auto& row : t.rows) {
    for (std::size_t c = 0; c < row.size() && c < width.size(); ++c) width[c] = std::max(width[c], row[c].size());
  }
  const auto line = [&](const std::vector<std::string>& cells) {
    std::string out = indent;
    for (std::size_t c = 0; c < width.size(); ++c) {
      const std::string cell = c < cells.size() ? cells[c] : "";
      out += cell + std::string(width[c] - cell.size() + (c + 1 < width.size() ? 2 : 0), ' ');
    }
    while (!out.empty() && out.back() == ' ') out.pop_back();
    return out + "\n";
  };
  std::string out = line(t.header);
  std::size_t total = 0;
  for (const std::size_t w : width) total += w + 2;
  out += indent + std::string(total - 2, '-') + "\n";
  for (const auto& row : t.rows) out += line(row);
  return out;
}

/// Words wrapped at `width` columns with an indent.
std::string wrapped(const std::string& words, const std::string& indent, std::size_t width = 100) {
  std::istringstream in(words);
  std::string out, line, word;
  while (in >> word) {
    if (!line.empty() && line.size() + 1 + word.size() > width) {
      out += indent + line + "\n";
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
  }
  if (!line.empty()) out += indent + line + "\n";
  return out;
}

std::string matrixLines(const SE3& T, const std::string& indent) {
  std::string out;
  for (int r = 0; r < 4; ++r) {
    out += indent + "[";
    for (int c = 0; c < 4; ++c) {
      const std::string v = fixedText(T.matrix()(r, c), c == 3 ? 6 : 9);
      out += std::string(v.size() < 13 ? 13 - v.size() : 1, ' ') + v;
    }
    out += " ]\n";
  }
  return out;
}

std::string transformLines(const report::TransformView& v, const std::string& name, const std::string& frame_note) {
  const Vec3 t = v.T.translation();
  const Eigen::Quaterniond q(v.T.rotation());
  std::string out = "  " + name + " =\n" + matrixLines(v.T, "    ");
  out += "    translation [m]:  x = " + report::pm(t.x(), v.sigma_translation_m.x(), 6) +
         "   y = " + report::pm(t.y(), v.sigma_translation_m.y(), 6) +
         "   z = " + report::pm(t.z(), v.sigma_translation_m.z(), 6) + "\n";
  out += "    rotation [deg]:   roll = " + report::pm(v.rpy_deg.x(), v.sigma_rotation_deg.x(), 4) +
         "   pitch = " + report::pm(v.rpy_deg.y(), v.sigma_rotation_deg.y(), 4) +
         "   yaw = " + report::pm(v.rpy_deg.z(), v.sigma_rotation_deg.z(), 4) + "\n";
  const double s = q.w() < 0 ? -1.0 : 1.0;
  out += "    quaternion xyzw:  " + fixedText(s * q.x(), 9) + " " + fixedText(s * q.y(), 9) + " " +
         fixedText(s * q.z(), 9) + " " + fixedText(s * q.w(), 9) + "\n";
  out += "    (+- are 1-sigma " + frame_note + ")\n";
  return out;
}

std::string histogramLines(const report::Histogram& h) {
  int max_count = 1;
  for (std::size_t k = 0; k < h.before.size(); ++k) max_count = std::max({max_count, h.before[k], h.after[k]});
  const int bar = 30;
  std::string out = "  bin [mm]            before                                   after\n";
  for (std::size_t k = 0; k < h.before.size(); ++k) {
    const std::string range = fixedText(h.edges_mm[k], 2) + " - " +
                              (k + 1 == h.before.size() ? std::string("...") : fixedText(h.edges_mm[k + 1], 2));
    const auto bars = [&](int n, char c) {
      const int len = static_cast<int>(static_cast<double>(n) / max_count * bar + (n > 0 ? 0.999 : 0));
      std::string s = std::to_string(n);
      s += std::string(6 - std::min<std::size_t>(6, s.size()), ' ') + std::string(len, c);
      return s + std::string(bar - len + 4, ' ');
    };
    out += "  " + range + std::string(range.size() < 20 ? 20 - range.size() : 1, ' ') + bars(h.before[k], '#') +
           bars(h.after[k], '=') + "\n";
  }
  while (out.find(" \n") != std::string::npos) out.replace(out.find(" \n"), 2, "\n");
  return out;
}

}  // namespace

std::string reportText(const CalibrationResult& r, const std::vector<SharedPlane>& planes) {
  const double total_s = totalSeconds(r.runtime);
  std::string out = "rigcal calibration report\n=========================\n\n";
  out += "status: " + std::string(toString(r.status)) + "   base lidar: " + r.base_lidar +
         "   lidars: " + std::to_string(r.lidars.size()) + "   keyframes: " + std::to_string(r.keyframe_stamps_ns.size()) +
         "   rigcal " + r.rigcal_version + "\n";
  out += "map thickness (RMS point-to-plane over all features): " + fixedText(r.map_thickness_m_before * 1000, 2) +
         " mm before -> " + fixedText(r.map_thickness_m_after * 1000, 2) + " mm after\n";
  out += "cost: " + report::sci(r.cost_initial) + " -> " + report::sci(r.cost_final) + " m^2 in " +
         std::to_string(r.iterations) + " iterations; runtime " + fixedText(total_s, 2) + " s\n\n";

  out += "SUMMARY (T_base_lidar: lidar frame -> base frame; 1-sigma in the base frame)\n" +
         aligned(report::summaryTable(r)) + wrapped(std::string(report::kSigmaNote) + ".", "  ") + "\n";
  out += "WARNINGS\n";
  if (r.warnings.empty()) out += "  none\n";
  for (const std::string& w : r.warnings) {
    std::string lines = wrapped(w.empty() ? "(empty warning)" : w, "    ");
    out += lines.replace(0, 4, "  - ");
  }
  out += "\n";

  for (const LidarResult& l : r.lidars) {
    out += "LIDAR " + l.name + (l.name == r.base_lidar ? " (base)" : "") + "\n";
    if (l.name == r.base_lidar) {
      out += "  the base lidar defines the base frame: T_base_lidar is the identity, fixed (gauge)\n";
      out += "  residual RMS: " + fixedText(l.residual_rms_m_before * 1000, 2) + " mm before -> " +
             fixedText(l.residual_rms_m * 1000, 2) + " mm after; " + std::to_string(l.features) + " features, " +
             std::to_string(l.points) + " points, " + std::to_string(l.scans) + " scans\n\n";
      continue;
    }
    out += wrapped(report::conventionWords(r, l), "  ");
    out += transformLines(report::viewOf(l.T_base_lidar, l.covariance), "T_base_lidar", "in the base frame");
    out += transformLines(report::inverseViewOf(l.T_base_lidar, l.covariance), "T_lidar_base (inverse)",
                          "in the lidar frame");
    const report::Change c = report::changeOf(l);
    out += "  change from the initial guess: " + fixedText(c.angle_deg, 4) + " deg, " + fixedText(c.distance_mm, 2) +
           " mm (dx dy dz = " + fixedText(c.d_translation_mm.x(), 2) + " " + fixedText(c.d_translation_mm.y(), 2) + " " +
           fixedText(c.d_translation_mm.z(), 2) + " mm; droll dpitch dyaw = " + fixedText(c.d_rpy_deg.x(), 4) + " " +
           fixedText(c.d_rpy_deg.y(), 4) + " " + fixedText(c.d_rpy_deg.z(), 4) + " deg)\n";
    out += "  residual RMS: " + fixedText(l.residual_rms_m_before * 1000, 2) + " mm before -> " +
           fixedText(l.residual_rms_m * 1000, 2) + " mm after; noise sigma " + fixedText(l.noise_sigma_m * 1000, 2) +
           " mm (" + (l.noise_estimated ? "estimated" : "given") + "); " + std::to_string(l.features) + " features, " +
           std::to_string(l.points) + " points, " + std::to_string(l.scans) + " scans\n";
    out += wrapped("observability: " + report::observabilityWords(l), "  ");
    if (!l.limited_by.empty()) out += wrapped("uncertainty " + report::uncertaintyWords(l), "  ");
    out += "\n";
  }
  if (!r.pairs.empty()) {
    out += "LIDAR PAIRS (T_a_b = T_base_a^-1 T_base_b maps points of b into a; 1-sigma in frame a)\n" +
           aligned(report::pairsTable(r)) + "\n";
  }
  out += "RESIDUALS (RMS point-to-plane distance of each lidar's points)\n" + aligned(report::residualTable(r)) + "\n";
  out += "PLANE THICKNESS (RMS point-to-plane distance of each feature)\n" + aligned(report::thicknessTable(r)) + "\n";
  if (!r.map.entries.empty()) {
    std::string what = "MAP QUALITY (merged map of every point; planes: " + fixedText(r.map.plane_voxel_m, 2) +
                       " m cubes seen by two or more lidars; cells: " + fixedText(r.map.cell_m, 2) + " m)";
    if (!r.map.reference.empty()) what += "\n  reference: " + r.map.reference;
    out += what + "\n" + aligned(report::mapTable(r)) + "\n";
  }
  if (!r.thickness_before_m.empty() || !r.thickness_after_m.empty()) {
    out += "PLANE-THICKNESS HISTOGRAM (features per bin; # before, = after)\n" +
           histogramLines(report::histogramOf(r.thickness_before_m, r.thickness_after_m, 20)) + "\n";
  }
  if (!planes.empty()) {
    out += "THICKEST SHARED PLANES OF THE MERGED MAP (the zoom images of report.html)\n" +
           aligned(report::planesTable(planes)) + "\n";
  }
  out += "CO-VISIBILITY (features shared by two lidars; diagonal: features of the lidar)\n" +
         aligned(report::covisibilityTable(r)) + "\n";
  out += "COST PER ITERATION [m^2]\n";
  for (const StageHistory& h : r.history) {
    out += "  " + h.name + ": " + std::to_string(h.iterations) + " iterations, " +
           (h.termination.empty() ? "-" : h.termination) + "\n";
    std::string costs;
    for (std::size_t i = 0; i < h.cost.size(); ++i) costs += (i ? " " : "") + report::sci(h.cost[i]);
    out += wrapped(costs, "    ");
  }
  if (r.history.empty()) out += "  (no history)\n";
  out += "\nTIME PER STAGE\n" + aligned(report::runtimeTable(r)) + "\n";
  out += "CONFIG (resolved)\n";
  if (r.config_echo.empty()) out += "  (not recorded)\n";
  for (const auto& [key, value] : r.config_echo) out += "  " + key + ": " + value + "\n";
  return out;
}

}  // namespace rigcal::io

// OUT/report.html (io/report.h reportHtml): self-contained, no scripts; images are base64 PNG data
// URIs. The same tables as report.txt, in the same order, with the figures beside them.
#include "rigcal/io/number_text.h"
#include "markup_escape.h"
#include "report_internal.h"

namespace rigcal::io {

namespace {

using report::Figure;
using report::Table;

std::string esc(const std::string& s) { return escapeMarkup(s, /*apostrophe=*/false); }

std::string table(const Table& t, const std::string& css_class = "") {
  std::string out = "<table" + (css_class.empty() ? "" : " class=\"" + css_class + "\"") + "><thead><tr>";
  for (const std::string& h : t.header) out += "<th>" + esc(h) + "</th>";
  out += "</tr></thead><tbody>\n";
  for (const auto& row : t.rows) {
    out += "<tr>";
    for (const std::string& cell : row) {
      const bool warn = cell == "WEAK";
      out += warn ? "<td class=\"bad\">" + esc(cell) + "</td>" : "<td>" + esc(cell) + "</td>";
    }
    out += "</tr>\n";
  }
  return out + "</tbody></table>\n";
}

std::string figureHtml(const Figure& f) {
  if (f.png.empty()) return "<figure><figcaption>" + esc(f.title) + ": image could not be rendered</figcaption></figure>\n";
  return "<figure id=\"" + esc(f.id) + "\"><img alt=\"" + esc(f.title) + "\" src=\"data:image/png;base64," +
         report::base64(f.png) + "\"><figcaption><b>" + esc(f.title) + ".</b> " + esc(f.caption) +
         "</figcaption></figure>\n";
}

/// The figures whose id starts with `prefix`, in a two-column grid (or one column for wide ones).
std::string figures(const std::vector<Figure>& all, const std::string& prefix, bool wide = false) {
  std::string out;
  for (const Figure& f : all) {
    if (f.id.rfind(prefix, 0) == 0) out += figureHtml(f);
  }
  return out.empty() ? "" : "<div class=\"" + std::string(wide ? "wide" : "grid") + "\">\n" + out + "</div>\n";
}

std::string matrixPre(const SE3& T) {
  std::string out;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      const std::string v = fixedText(T.matrix()(r, c), c == 3 ? 6 : 9);
      out += std::string(v.size() < 13 ? 13 - v.size() : 1, ' ') + v;
    }
    out += "\n";
  }
  return out;
}

std::string transformBlock(const report::TransformView& v, const std::string& name, const std::string& frame) {
  const Vec3 t = v.T.translation();
  std::string out = "<h4>" + esc(name) + "</h4><pre>" + matrixPre(v.T) + "</pre>\n<table class=\"kv\">";
  out += "<tr><th>translation [m]</th><td>x = " + report::pm(t.x(), v.sigma_translation_m.x(), 6) + "</td><td>y = " +
         report::pm(t.y(), v.sigma_translation_m.y(), 6) + "</td><td>z = " + report::pm(t.z(), v.sigma_translation_m.z(), 6) +
         "</td></tr>";
  out += "<tr><th>rotation [deg]</th><td>roll = " + report::pm(v.rpy_deg.x(), v.sigma_rotation_deg.x(), 4) +
         "</td><td>pitch = " + report::pm(v.rpy_deg.y(), v.sigma_rotation_deg.y(), 4) + "</td><td>yaw = " +
         report::pm(v.rpy_deg.z(), v.sigma_rotation_deg.z(), 4) + "</td></tr></table>\n";
  return out + "<p class=\"note\">+- are 1-sigma in the " + esc(frame) + " frame.</p>\n";
}

const char* kStyle = R"(<style>
body{font-family:system-ui,-apple-system,"Segoe UI",Helvetica,Arial,sans-serif;margin:24px auto;max-width:1240px;color:#222;padding:0 12px}
h1{margin-bottom:4px}h2{border-bottom:1px solid #ccc;padding-bottom:3px;margin-top:32px}
table{border-collapse:collapse;margin:8px 0;font-size:14px}th,td{border:1px solid #ccc;padding:3px 8px;text-align:left}
th{background:#f2f2f2}td{font-variant-numeric:tabular-nums}table.kv th{width:130px}
.status{display:inline-block;padding:2px 10px;border-radius:4px;color:#fff;font-weight:bold}
.ok{background:#2a8a2a}.notok{background:#c0392b}td.bad{color:#c0392b;font-weight:bold}
.grid{display:grid;grid-template-columns:repeat(auto-fit,minmax(560px,1fr));gap:12px}
.wide{display:grid;grid-template-columns:1fr;gap:12px}table.summary td{white-space:nowrap}
figure{margin:0}figure img{max-width:100%;border:1px solid #ddd}figcaption{font-size:13px;color:#555}
pre{background:#f7f7f7;padding:6px;font-size:13px}.note{font-size:13px;color:#555}.warn{color:#c0392b}
</style>
)";

}  // namespace

std::string report::html(const CalibrationResult& r, const MergedClouds& before, const MergedClouds& after,
                         const std::vector<SharedPlane>& planes, const ReportSettings& settings) {
  const std::vector<Figure> figs = renderFigures(r, before, after, planes, settings);
  const double total_s = totalSeconds(r.runtime);
  const bool ok = r.status == CalibrationStatus::kOk;
  std::string out = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>rigcal report: " +
                    esc(r.base_lidar) + " rig, " + toString(r.status) + "</title>\n" + kStyle + "</head><body>\n";
  out += "<h1>rigcal calibration report</h1>\n<p><span class=\"status " + std::string(ok ? "ok" : "notok") + "\">" +
         esc(toString(r.status)) + "</span> base lidar <b>" + esc(r.base_lidar) + "</b>, " +
         std::to_string(r.lidars.size()) + " lidars, " + std::to_string(r.keyframe_stamps_ns.size()) +
         " keyframes, rigcal " + esc(r.rigcal_version) + "</p>\n";
  out += "<p>Map thickness (RMS point-to-plane over all features): <b>" + fixedText(r.map_thickness_m_before * 1000, 2) +
         " mm</b> before &rarr; <b>" + fixedText(r.map_thickness_m_after * 1000, 2) + " mm</b> after. Cost " +
         report::sci(r.cost_initial) + " &rarr; " + report::sci(r.cost_final) + " m&sup2; in " +
         std::to_string(r.iterations) + " iterations, " + fixedText(total_s, 2) + " s.</p>\n";
  out += "<h2>Summary</h2>\n<p class=\"note\">T_base_lidar maps points from the lidar frame into the base lidar "
         "frame; angles intrinsic Z-Y-X (R = Rz(yaw) Ry(pitch) Rx(roll)); 1-sigma in the base frame; " +
         std::string(kSigmaNote) + ".</p>\n" +
         table(summaryTable(r), "summary");
  out += "<h2>Warnings</h2>\n";
  if (r.warnings.empty()) out += "<p>none</p>\n";
  else {
    out += "<ul>";
    for (const std::string& w : r.warnings) out += "<li class=\"warn\">" + esc(w) + "</li>";
    out += "</ul>\n";
  }
  out += "<h2>Merged map</h2>\n" + figures(figs, "map_top") + figures(figs, "map_side");
  if (before.size() == 0 && after.size() == 0) out += "<p class=\"note\">No merged point clouds were given.</p>\n";
  if (!planes.empty()) {
    out += "<h2>Thickest shared planes</h2>\n" + table(planesTable(planes)) + figures(figs, "plane_", true);
  }
  for (const LidarResult& l : r.lidars) {
    if (l.name == r.base_lidar) {
      out += "<h2>Lidar " + esc(l.name) + " (base)</h2>\n<p>The base lidar defines the base frame: T_base_lidar is "
             "the identity, fixed (gauge). Residual RMS " + fixedText(l.residual_rms_m_before * 1000, 2) +
             " mm before &rarr; " + fixedText(l.residual_rms_m * 1000, 2) + " mm after; " +
             std::to_string(l.features) + " features.</p>\n";
      continue;
    }
    out += "<h2>Lidar " + esc(l.name) + "</h2>\n<p>" + esc(conventionWords(r, l)) + "</p>\n";
    out += transformBlock(viewOf(l.T_base_lidar, l.covariance), "T_base_lidar", "base");
    out += transformBlock(inverseViewOf(l.T_base_lidar, l.covariance), "T_lidar_base (inverse)", "lidar");
    const Change c = changeOf(l);
    out += "<p>Change from the initial guess: <b>" + fixedText(c.angle_deg, 4) + " deg, " + fixedText(c.distance_mm, 2) +
           " mm</b> (dx dy dz = " + fixedText(c.d_translation_mm.x(), 2) + " " + fixedText(c.d_translation_mm.y(), 2) +
           " " + fixedText(c.d_translation_mm.z(), 2) + " mm; droll dpitch dyaw = " + fixedText(c.d_rpy_deg.x(), 4) +
           " " + fixedText(c.d_rpy_deg.y(), 4) + " " + fixedText(c.d_rpy_deg.z(), 4) + " deg).</p>\n";
    out += "<p>Residual RMS " + fixedText(l.residual_rms_m_before * 1000, 2) + " mm before &rarr; " +
           fixedText(l.residual_rms_m * 1000, 2) + " mm after; " + std::to_string(l.features) + " features.</p>\n";
    out += "<p" + std::string(l.observability.ok ? "" : " class=\"warn\"") + ">Observability: " +
           esc(observabilityWords(l)) + "</p>\n";
    if (!l.limited_by.empty()) out += "<p>Uncertainty " + esc(uncertaintyWords(l)) + ".</p>\n";
  }
  if (!r.pairs.empty()) {
    out += "<h2>Lidar pairs</h2>\n<p class=\"note\">T_a_b = T_base_a<sup>-1</sup> T_base_b maps points of b into a; "
           "1-sigma in frame a.</p>\n" + table(pairsTable(r));
  }
  out += "<h2>Residuals</h2>\n" + table(residualTable(r)) + table(thicknessTable(r)) + figures(figs, "thickness");
  if (!r.map.entries.empty())
    out += "<h2>Map quality</h2>\n<p>Merged map of every point on the result's poses: shared planes are " +
           esc(fixedText(r.map.plane_voxel_m, 2)) + " m cubes seen by two or more lidars, occupied cells " +
           esc(fixedText(r.map.cell_m, 2)) + " m" +
           (r.map.reference.empty() ? std::string() : "; reference: " + esc(r.map.reference)) + ".</p>\n" +
           table(mapTable(r));
  out += "<h2>Co-visibility</h2>\n<p class=\"note\">Features shared by two lidars; diagonal: features of the "
         "lidar.</p>\n" + table(covisibilityTable(r));
  out += "<h2>Cost per iteration</h2>\n" + figures(figs, "cost");
  Table history{{"stage", "iterations", "termination", "cost first [m^2]", "cost last [m^2]"}, {}};
  for (const StageHistory& h : r.history) {
    history.rows.push_back({h.name, std::to_string(h.iterations), h.termination,
                            h.cost.empty() ? "-" : sci(h.cost.front()), h.cost.empty() ? "-" : sci(h.cost.back())});
  }
  out += table(history);
  out += "<h2>Time per stage</h2>\n" + table(runtimeTable(r));
  Table config{{"key", "value"}, {}};
  for (const auto& [key, value] : r.config_echo) config.rows.push_back({key, value});
  out += "<h2>Config (resolved)</h2>\n" + (config.rows.empty() ? std::string("<p>not recorded</p>\n") : table(config));
  return out + "</body></html>\n";
}

std::string reportHtml(const CalibrationResult& result, const MergedClouds& before, const MergedClouds& after,
                       const ReportSettings& settings) {
  return report::html(result, before, after, thickestSharedPlanes(before, after, settings), settings);
}

}  // namespace rigcal::io

// Shared report numbers (io/report_internal.h) and writeReport; the text is in report_text.cpp, the
// HTML in report_html.cpp, the images in report_images.cpp.
#include "rigcal/io/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "rigcal/core/error.h"
#include "report_internal.h"

namespace rigcal::io {

namespace report {

namespace {
constexpr double kRadToDeg = 180.0 / M_PI;

double wrapDeg(double a) {
  while (a > 180.0) a -= 360.0;
  while (a <= -180.0) a += 360.0;
  return a;
}
}  // namespace

TransformView viewOf(const SE3& T, const Mat6& covariance) {
  TransformView v;
  v.T = T;
  v.covariance = covariance;
  v.rpy_deg = rpyFromRotation(T.rotation()) * kRadToDeg;
  v.sigma_rotation_deg = covariance.diagonal().head<3>().cwiseSqrt() * kRadToDeg;
  v.sigma_translation_m = covariance.diagonal().tail<3>().cwiseSqrt();
  return v;
}

TransformView inverseViewOf(const SE3& T, const Mat6& covariance) {
  // T_true = E(d) T  =>  T_true^-1 = T^-1 E(d)^-1 = E(-Ad(T^-1) d) T^-1 to first order, so the
  // perturbation of the inverse (left, in the lidar frame) is -Ad(T^-1) d.
  const SE3 T_inv = T.inverse();
  const Mat6 A = adjoint(T_inv);
  return viewOf(T_inv, A * covariance * A.transpose());
}

Change changeOf(const LidarResult& l) {
  Change c;
  c.angle_deg = rotationDistance(l.T_base_lidar_initial, l.T_base_lidar) * kRadToDeg;
  c.distance_mm = translationDistance(l.T_base_lidar_initial, l.T_base_lidar) * 1000.0;
  c.d_translation_mm = (l.T_base_lidar.translation() - l.T_base_lidar_initial.translation()) * 1000.0;
  const Vec3 a = rpyFromRotation(l.T_base_lidar.rotation()) * kRadToDeg;
  const Vec3 b = rpyFromRotation(l.T_base_lidar_initial.rotation()) * kRadToDeg;
  for (int i = 0; i < 3; ++i) c.d_rpy_deg(i) = wrapDeg(a(i) - b(i));
  return c;
}

Stats statsOf(std::vector<double> v) {
  Stats s;
  s.count = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  double sum = 0, sum2 = 0;
  for (const double x : v) sum += x, sum2 += x * x;
  const auto at = [&v](double q) { return v[static_cast<std::size_t>(std::lround(q * static_cast<double>(v.size() - 1)))]; };
  s.mean = sum / static_cast<double>(v.size());
  s.rms = std::sqrt(sum2 / static_cast<double>(v.size()));
  s.median = at(0.5), s.p90 = at(0.9), s.p99 = at(0.99), s.max = v.back();
  return s;
}

Histogram histogramOf(const std::vector<double>& before_m, const std::vector<double>& after_m, int bins) {
  Histogram h;
  bins = std::max(bins, 1);
  std::vector<double> all(before_m);
  all.insert(all.end(), after_m.begin(), after_m.end());
  // Range up to the 99th percentile of both, so one clutter feature does not squeeze the rest.
  const double top_mm = std::max(statsOf(all).p99 * 1000.0, 1e-3);
  for (int k = 0; k <= bins; ++k) h.edges_mm.push_back(top_mm * k / bins);
  const auto fill = [&](const std::vector<double>& values, std::vector<int>& counts) {
    counts.assign(static_cast<std::size_t>(bins), 0);
    for (const double v : values) {
      if (!std::isfinite(v)) continue;
      const int k = std::clamp(static_cast<int>(v * 1000.0 / top_mm * bins), 0, bins - 1);
      ++counts[static_cast<std::size_t>(k)];
    }
  };
  fill(before_m, h.before);
  fill(after_m, h.after);
  return h;
}

std::string sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string base64(const std::vector<std::uint8_t>& bytes) {
  static const char* const kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t n = (std::uint32_t(bytes[i]) << 16) | (i + 1 < bytes.size() ? std::uint32_t(bytes[i + 1]) << 8 : 0) |
                            (i + 2 < bytes.size() ? std::uint32_t(bytes[i + 2]) : 0);
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(n >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[n & 63] : '=';
  }
  return out;
}

}  // namespace report

std::vector<std::string> writeReport(const CalibrationResult& result, const MergedClouds& before,
                                     const MergedClouds& after, const std::string& out_dir,
                                     const ReportSettings& settings) {
  if (std::string why; !settings.isValid(&why)) throw Error(ErrorKind::kUsage, "invalid settings: " + why);
  for (const auto* cloud : {&before, &after}) {
    const std::string problem = cloud->check();
    if (!problem.empty()) throw Error(ErrorKind::kData, out_dir, "inconsistent merged cloud for the report: " + problem);
  }
  const std::vector<SharedPlane> planes = thickestSharedPlanes(before, after, settings);
  const std::filesystem::path dir(out_dir);
  const std::vector<std::pair<std::string, std::string>> files = {
      {(dir / "report.txt").string(), reportText(result, planes)},
      {(dir / "report.html").string(), report::html(result, before, after, planes, settings)}};
  std::vector<std::string> written;
  for (const auto& [path, text] : files) {
    std::ofstream out(path, std::ios::binary);
    out << text;
    out.close();
    if (!out) throw Error(ErrorKind::kData, path, "cannot write the report");
    written.push_back(path);
  }
  return written;
}

}  // namespace rigcal::io

// The report's images (io/report_internal.h renderFigures), drawn with OpenCV and encoded to PNG in
// memory: map views coloured by lidar, shared-plane cross-sections, thickness histogram, cost plot.
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "rigcal/io/number_text.h"
#include "report_internal.h"

namespace rigcal::io::report {

namespace {

const cv::Scalar kWhite(255, 255, 255), kBlack(0, 0, 0), kGrey(150, 150, 150), kLight(225, 225, 225);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kFontScale = 0.45;
constexpr int kTitleHeight = 28, kFooterHeight = 30;

/// Lidar k's colour (BGR), a colour-blind-friendly categorical palette.
cv::Vec3b colourOf(std::size_t k) {
  static const cv::Vec3b kPalette[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44},   {40, 39, 214},
                                       {189, 103, 148}, {75, 86, 140}, {194, 119, 227}, {127, 127, 127},
                                       {34, 189, 188},  {207, 190, 23}};
  return kPalette[k % (sizeof kPalette / sizeof kPalette[0])];
}

cv::Scalar scalarOf(const cv::Vec3b& c) { return cv::Scalar(c[0], c[1], c[2]); }

void text(cv::Mat& img, const std::string& s, cv::Point at, const cv::Scalar& colour = kBlack, double scale = kFontScale) {
  cv::putText(img, s, at, kFont, scale, colour, 1, cv::LINE_AA);
}

std::vector<std::uint8_t> png(const cv::Mat& img) {
  std::vector<std::uint8_t> bytes;
  if (!cv::imencode(".png", img, bytes)) bytes.clear();
  return bytes;
}

/// A round length near `target` (1, 2 or 5 times a power of ten).
double niceLength(double target) {
  const double p = std::pow(10.0, std::floor(std::log10(std::max(target, 1e-9))));
  for (const double f : {5.0, 2.0, 1.0}) {
    if (f * p <= target) return f * p;
  }
  return p;
}

std::string lengthText(double m) {
  return m >= 1.0 ? fixedText(m, m < 10 ? 1 : 0) + " m" : fixedText(m * 1000.0, m < 0.01 ? 1 : 0) + " mm";
}

void legend(cv::Mat& img, const std::vector<std::string>& names, int y) {
  int x = 8;
  for (std::size_t k = 0; k < names.size(); ++k) {
    cv::rectangle(img, cv::Rect(x, y - 10, 12, 12), scalarOf(colourOf(k)), cv::FILLED);
    text(img, names[k], {x + 16, y});
    int baseline = 0;
    x += 16 + cv::getTextSize(names[k], kFont, kFontScale, 1, &baseline).width + 14;
  }
}

// ---- map views -----------------------------------------------------------------------------------

struct Bounds {
  double u0 = 0, u1 = 1, v0 = 0, v1 = 1;  // [m]
};

/// 0.5 % .. 99.5 % percentiles of two coordinates with a 5 % margin (outliers do not shrink the map).
Bounds boundsOf(const MergedClouds& c, int axis_u, int axis_v) {
  Bounds b;
  const std::size_t stride = std::max<std::size_t>(1, c.size() / 200000);
  std::vector<float> u, v;
  for (std::size_t i = 0; i < c.size(); i += stride) {
    u.push_back(c.points_W(axis_u, static_cast<Eigen::Index>(i)));
    v.push_back(c.points_W(axis_v, static_cast<Eigen::Index>(i)));
  }
  if (u.empty()) return b;
  const auto pct = [](std::vector<float>& x, double q) {
    const auto k = static_cast<std::size_t>(q * static_cast<double>(x.size() - 1));
    std::nth_element(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(k), x.end());
    return static_cast<double>(x[k]);
  };
  b.u0 = pct(u, 0.005), b.u1 = pct(u, 0.995), b.v0 = pct(v, 0.005), b.v1 = pct(v, 0.995);
  const double mu = 0.05 * std::max(b.u1 - b.u0, 0.1), mv = 0.05 * std::max(b.v1 - b.v0, 0.1);
  b.u0 -= mu, b.u1 += mu, b.v0 -= mv, b.v1 += mv;
  return b;
}

/// Density image of one projection: colour = mean lidar colour of the pixel's points, strength =
/// log point count, on white; equal scale on both axes.
cv::Mat mapView(const MergedClouds& c, int axis_u, int axis_v, const Bounds& b, const ReportSettings& s,
                const std::string& title) {
  const double du = b.u1 - b.u0, dv = b.v1 - b.v0;
  const double scale = std::min(s.map_image_width_px / du, s.map_image_max_height_px / dv);  // [px/m]
  const int w = std::max(1, static_cast<int>(std::ceil(du * scale)));
  const int h = std::max(1, static_cast<int>(std::ceil(dv * scale)));
  std::vector<float> sum(static_cast<std::size_t>(w) * h * 3, 0.0f);
  std::vector<int> count(static_cast<std::size_t>(w) * h, 0);
  for (std::size_t i = 0; i < c.size(); ++i) {
    const auto col = static_cast<Eigen::Index>(i);
    const int x = static_cast<int>((c.points_W(axis_u, col) - b.u0) * scale);
    const int y = static_cast<int>((b.v1 - c.points_W(axis_v, col)) * scale);
    if (x < 0 || y < 0 || x >= w || y >= h) continue;
    const std::size_t p = static_cast<std::size_t>(y) * w + x;
    const cv::Vec3b colour = colourOf(static_cast<std::size_t>(c.lidar[i]));
    for (int ch = 0; ch < 3; ++ch) sum[3 * p + ch] += colour[ch];
    ++count[p];
  }
  std::vector<int> nonzero;
  for (const int n : count) {
    if (n > 0) nonzero.push_back(n);
  }
  double saturation = 1.0;
  if (!nonzero.empty()) {
    const auto k = static_cast<std::ptrdiff_t>(0.9 * static_cast<double>(nonzero.size() - 1));
    std::nth_element(nonzero.begin(), nonzero.begin() + k, nonzero.end());
    saturation = std::max(1, nonzero[static_cast<std::size_t>(k)]);
  }
  cv::Mat img(h + kTitleHeight + kFooterHeight, w, CV_8UC3, kWhite);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t p = static_cast<std::size_t>(y) * w + x;
      if (count[p] == 0) continue;
      const double alpha = 0.3 + 0.7 * std::min(1.0, std::log1p(count[p]) / std::log1p(saturation));
      cv::Vec3b& out = img.at<cv::Vec3b>(y + kTitleHeight, x);
      for (int ch = 0; ch < 3; ++ch) {
        out[ch] = cv::saturate_cast<uchar>(255.0 * (1.0 - alpha) + alpha * sum[3 * p + ch] / count[p]);
      }
    }
  }
  text(img, title, {8, 19}, kBlack, 0.55);
  const double bar_m = niceLength(du / 5.0);
  const int bar_px = static_cast<int>(bar_m * scale);
  const int y_bar = h + kTitleHeight + 20;
  cv::line(img, {w - bar_px - 10, y_bar}, {w - 10, y_bar}, kBlack, 2);
  text(img, lengthText(bar_m), {w - bar_px - 10, y_bar - 5});
  legend(img, c.lidar_names, y_bar);
  return img;
}

// ---- shared-plane zoom ---------------------------------------------------------------------------

/// Cross-section of one plane: horizontal = position along the plane's main axis [m], vertical =
/// signed distance from the best-fit plane [mm] (exaggerated), points within the voxel.
cv::Mat planePanel(const MergedClouds& c, const Eigen::Vector3d& centre, const Eigen::Vector3d& normal,
                   const Eigen::Vector3d& axis, double half_extent, double band_m, const std::string& title) {
  const int w = 420, h = 240, left = 56, top = kTitleHeight, bottom = 26;
  cv::Mat img(top + h + bottom, left + w + 10, CV_8UC3, kWhite);
  const Eigen::Vector3d side = normal.cross(axis).normalized();
  cv::rectangle(img, cv::Rect(left, top, w, h), kLight, 1);
  cv::line(img, {left, top + h / 2}, {left + w, top + h / 2}, kLight, 1);
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector3d d = c.points_W.col(static_cast<Eigen::Index>(i)).cast<double>() - centre;
    const double a = d.dot(axis), s = d.dot(side), n = d.dot(normal);
    if (std::abs(a) > half_extent || std::abs(s) > half_extent || std::abs(n) > band_m) continue;
    const int x = left + static_cast<int>((a + half_extent) / (2 * half_extent) * (w - 1));
    const int y = top + static_cast<int>((band_m - n) / (2 * band_m) * (h - 1));
    cv::rectangle(img, cv::Rect(x, y, 2, 2), scalarOf(colourOf(static_cast<std::size_t>(c.lidar[i]))), cv::FILLED);
  }
  const double band_mm = band_m * 1000.0;
  text(img, "+" + fixedText(band_mm, 0) + " mm", {2, top + 10});
  text(img, "0", {left - 14, top + h / 2 + 4});
  text(img, "-" + fixedText(band_mm, 0) + " mm", {2, top + h});
  text(img, "along plane: " + lengthText(2 * half_extent), {left, top + h + 18}, kGrey);
  text(img, title, {left, 19}, kBlack, 0.5);
  return img;
}

cv::Mat planeZoom(const MergedClouds& before, const MergedClouds& after, const SharedPlane& p) {
  const double band = std::max(0.01, 4.0 * std::max(p.thickness_before_m, p.thickness_after_m));
  const cv::Mat b = planePanel(before, p.centre_before_W, p.normal_before_W, p.axis_before_W, p.half_extent_m, band,
                               "before: RMS thickness " + fixedText(p.thickness_before_m * 1000, 1) + " mm");
  const cv::Mat a = planePanel(after, p.centre_W, p.normal_W, p.axis_W, p.half_extent_m, band,
                               "after: RMS thickness " + fixedText(p.thickness_after_m * 1000, 1) + " mm");
  cv::Mat both;
  cv::hconcat(b, a, both);
  cv::Mat footer(kFooterHeight, both.cols, CV_8UC3, kWhite);
  legend(footer, after.lidar_names, 20);
  cv::vconcat(both, footer, both);
  return both;
}

// ---- plots ---------------------------------------------------------------------------------------

cv::Mat histogramPlot(const Histogram& hist) {
  const int w = 560, h = 220, left = 50, top = kTitleHeight, bottom = 46;
  cv::Mat img(top + h + bottom, left + w + 20, CV_8UC3, kWhite);
  const auto bins = static_cast<int>(hist.before.size());
  int max_count = 1;
  for (int k = 0; k < bins; ++k) max_count = std::max({max_count, hist.before[k], hist.after[k]});
  const double bw = static_cast<double>(w) / std::max(bins, 1);
  const cv::Scalar before_colour(170, 170, 170), after_colour = scalarOf(colourOf(0));
  for (int k = 0; k < bins; ++k) {
    const int x = left + static_cast<int>(k * bw);
    const int hb = static_cast<int>(static_cast<double>(hist.before[k]) / max_count * h);
    const int ha = static_cast<int>(static_cast<double>(hist.after[k]) / max_count * h);
    const int half = std::max(1, static_cast<int>(bw / 2) - 1);
    if (hb > 0) cv::rectangle(img, cv::Rect(x, top + h - hb, half, hb), before_colour, cv::FILLED);
    if (ha > 0) cv::rectangle(img, cv::Rect(x + half, top + h - ha, half, ha), after_colour, cv::FILLED);
  }
  cv::line(img, {left, top + h}, {left + w, top + h}, kBlack, 1);
  cv::line(img, {left, top}, {left, top + h}, kBlack, 1);
  text(img, std::to_string(max_count), {4, top + 10});
  text(img, "0", {left - 14, top + h});
  for (int k = 0; k <= bins; k += std::max(1, bins / 6)) {
    const int x = left + static_cast<int>(k * bw);
    cv::line(img, {x, top + h}, {x, top + h + 4}, kBlack, 1);
    text(img, fixedText(hist.edges_mm[static_cast<std::size_t>(k)], 1), {x - 10, top + h + 18});
  }
  text(img, "RMS plane thickness per feature [mm] (last bin: everything beyond)", {left, top + h + 38}, kGrey);
  text(img, "features per bin", {left, 19}, kGrey);
  cv::rectangle(img, cv::Rect(left + w - 150, 8, 12, 12), before_colour, cv::FILLED);
  text(img, "before", {left + w - 134, 19});
  cv::rectangle(img, cv::Rect(left + w - 70, 8, 12, 12), after_colour, cv::FILLED);
  text(img, "after", {left + w - 54, 19});
  return img;
}

cv::Mat costPlot(const std::vector<StageHistory>& history) {
  const int w = 560, h = 220, left = 70, top = kTitleHeight, bottom = 46;
  cv::Mat img(top + h + bottom, left + w + 20, CV_8UC3, kWhite);
  double lo = INFINITY, hi = -INFINITY;
  std::size_t total = 0;
  for (const StageHistory& s : history) {
    for (const double c : s.cost) {
      if (c > 0 && std::isfinite(c)) lo = std::min(lo, std::log10(c)), hi = std::max(hi, std::log10(c));
    }
    total += s.cost.size();
  }
  if (!std::isfinite(lo) || total == 0) return cv::Mat();
  if (hi - lo < 1e-3) lo -= 0.5, hi += 0.5;
  const double dx = static_cast<double>(w) / std::max<std::size_t>(total - 1, 1);
  const auto ypix = [&](double c) { return top + static_cast<int>((hi - std::log10(c)) / (hi - lo) * h); };
  cv::rectangle(img, cv::Rect(left, top, w, h), kLight, 1);
  std::size_t at = 0;
  for (std::size_t k = 0; k < history.size(); ++k) {
    const StageHistory& s = history[k];
    const int x0 = left + static_cast<int>(at * dx);
    cv::line(img, {x0, top}, {x0, top + h}, kLight, 1);
    text(img, s.name, {x0 + 3, top + h + 16 + 14 * static_cast<int>(k % 2)}, kGrey, 0.4);
    cv::Point prev(-1, -1);
    for (std::size_t i = 0; i < s.cost.size(); ++i, ++at) {
      if (!(s.cost[i] > 0) || !std::isfinite(s.cost[i])) continue;
      const cv::Point p(left + static_cast<int>(at * dx), ypix(s.cost[i]));
      if (prev.x >= 0) cv::line(img, prev, p, scalarOf(colourOf(k)), 2, cv::LINE_AA);
      cv::circle(img, p, 2, scalarOf(colourOf(k)), cv::FILLED);
      prev = p;
    }
  }
  text(img, sci(std::pow(10.0, hi)), {2, top + 10});
  text(img, sci(std::pow(10.0, lo)), {2, top + h});
  text(img, "cost [m^2], log scale, per accepted iteration", {left, 19}, kGrey);
  return img;
}

}  // namespace

std::vector<Figure> renderFigures(const CalibrationResult& result, const MergedClouds& before,
                                  const MergedClouds& after, const std::vector<SharedPlane>& planes,
                                  const ReportSettings& settings) {
  std::vector<Figure> figures;
  const MergedClouds& reference = after.size() ? after : before;
  if (reference.size()) {
    const Bounds top = boundsOf(reference, 0, 1), side = boundsOf(reference, 0, 2);
    for (const auto& [cloud, when] : {std::pair<const MergedClouds*, std::string>{&before, "before"}, {&after, "after"}}) {
      if (!cloud->size()) continue;
      figures.push_back({"map_top_" + when, "Top-down view (x right, y up), " + when,
                         "Merged map of every keyframe and lidar, coloured by lidar, " + when + " calibration.",
                         png(mapView(*cloud, 0, 1, top, settings, "top-down (x, y), " + when))});
      figures.push_back({"map_side_" + when, "Side view (x right, z up), " + when,
                         "The same map seen from the side: floors, ceilings and roofs are lines whose width is "
                         "the misalignment.",
                         png(mapView(*cloud, 0, 2, side, settings, "side (x, z), " + when))});
    }
  }
  for (std::size_t k = 0; k < planes.size(); ++k) {
    const SharedPlane& p = planes[k];
    std::string lidars;
    for (const std::string& n : p.lidars) lidars += (lidars.empty() ? "" : ", ") + n;
    figures.push_back({"plane_" + std::to_string(k + 1),
                       "Shared plane " + std::to_string(k + 1) + " at (" + fixedText(p.centre_W.x(), 2) + ", " +
                           fixedText(p.centre_W.y(), 2) + ", " + fixedText(p.centre_W.z(), 2) + ") m",
                       "Cross-section through one of the thickest planes seen by " + lidars +
                           ": distance from the best-fit plane (vertical, exaggerated) along the plane.",
                       png(planeZoom(before, after, p))});
  }
  if (!result.thickness_before_m.empty() || !result.thickness_after_m.empty()) {
    const Histogram hist = histogramOf(result.thickness_before_m, result.thickness_after_m, settings.histogram_bins);
    figures.push_back({"thickness_histogram", "Plane thickness per feature",
                       "RMS point-to-plane distance of each feature's points, before and after.",
                       png(histogramPlot(hist))});
  }
  const cv::Mat cost = costPlot(result.history);
  if (!cost.empty()) {
    figures.push_back({"cost", "Cost per iteration", "Total cost after each accepted step, stage by stage.", png(cost)});
  }
  return figures;
}

}  // namespace rigcal::io::report

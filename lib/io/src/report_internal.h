// Internal to lib/io: what report.txt and report.html share (derived numbers per lidar, statistics,
// histogram) and the OpenCV figure renderer (report_images.cpp). Plain std/Eigen types only.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rigcal/core/calibration_result.h"
#include "rigcal/io/merged_cloud.h"
#include "rigcal/io/report.h"

namespace rigcal::io::report {

/// What the +- of the report mean (docs/algorithms.md "Reported covariance").
inline constexpr const char* kSigmaNote =
    "1-sigma from the reported covariance, every base pose marginalised: the covering of the point-noise "
    "forms (Laplace, BALM2 eq. 52 sandwich, empirical sandwich) and of the terms measured on the capture "
    "(keyframe jackknife, association spread), plus the consider term of the sensors' common intrinsic "
    "errors; each lidar's section names the term that limits it. The observable column and the status "
    "judge the covering without the consider term: what the capture itself determines";

/// The numbers of one extrinsic as the report shows them.
struct TransformView {
  SE3 T = SE3::Identity();
  Mat6 covariance = Mat6::Zero();
  Vec3 rpy_deg = Vec3::Zero();
  Vec3 sigma_rotation_deg = Vec3::Zero();
  Vec3 sigma_translation_m = Vec3::Zero();
};

/// T_base_lidar and its inverse T_lidar_base with covariance Ad(T^-1) Sigma Ad(T^-1)^T (the [+]
/// perturbation moved into the lidar frame).
TransformView viewOf(const SE3& T, const Mat6& covariance);
TransformView inverseViewOf(const SE3& T, const Mat6& covariance);

/// Change of the estimate from the initial guess.
struct Change {
  double angle_deg = 0.0;          ///< angle of R_init^T R_est
  double distance_mm = 0.0;        ///< |t_est - t_init|
  Vec3 d_translation_mm = Vec3::Zero();
  Vec3 d_rpy_deg = Vec3::Zero();   ///< wrapped to (-180, 180]
};
Change changeOf(const LidarResult& l);

struct Stats {
  std::size_t count = 0;
  double rms = 0, mean = 0, median = 0, p90 = 0, p99 = 0, max = 0;
};
Stats statsOf(std::vector<double> values);

struct Histogram {
  std::vector<double> edges_mm;            ///< bins + 1 edges [mm]
  std::vector<int> before, after;          ///< counts per bin (the last bin holds everything beyond)
};
Histogram histogramOf(const std::vector<double>& before_m, const std::vector<double>& after_m, int bins);

/// "1.23e+02"-style compact number for costs.
std::string sci(double v);

struct Figure {
  std::string id;                    ///< anchor name, e.g. "map_top_after"
  std::string title;
  std::string caption;
  std::vector<std::uint8_t> png;     ///< PNG bytes (empty when rendering failed)
};

/// Base64 (RFC 4648, with padding).
std::string base64(const std::vector<std::uint8_t>& bytes);

/// The report's images: map top/side before/after (when the clouds are non-empty), one zoom per
/// shared plane, the thickness histogram and the cost per iteration.
std::vector<Figure> renderFigures(const CalibrationResult& result, const MergedClouds& before,
                                  const MergedClouds& after, const std::vector<SharedPlane>& planes,
                                  const ReportSettings& settings);

/// report.html with precomputed planes (reportHtml computes them first).
std::string html(const CalibrationResult& result, const MergedClouds& before, const MergedClouds& after,
                 const std::vector<SharedPlane>& planes, const ReportSettings& settings);

/// A plain table: header row and body rows of cells, for the text (aligned columns) and the HTML.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

/// The tables both reports show, in order.
Table summaryTable(const CalibrationResult& result);
Table covisibilityTable(const CalibrationResult& result);
Table residualTable(const CalibrationResult& result);   ///< per lidar
Table thicknessTable(const CalibrationResult& result);  ///< per-feature thickness statistics
Table mapTable(const CalibrationResult& result);        ///< map quality per set of extrinsics
Table runtimeTable(const CalibrationResult& result);
Table planesTable(const std::vector<SharedPlane>& planes);
Table pairsTable(const CalibrationResult& result);

/// Sentences in words for a lidar: frame convention, observability.
std::string conventionWords(const CalibrationResult& result, const LidarResult& lidar);
std::string observabilityWords(const LidarResult& lidar);

/// "limited by <term> (largest 1-sigma: point noise a deg / b mm, ...; reported ...)": which
/// covariance term dominates and each term's largest rotation and translation 1-sigma; empty when
/// the lidar has no terms (the base lidar).
std::string uncertaintyWords(const LidarResult& lidar);

/// "value +- sigma" with fixed decimals.
std::string pm(double value, double sigma, int decimals);

}  // namespace rigcal::io::report

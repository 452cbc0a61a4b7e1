// Everything a calibration run produced, in core types: what the results files, the report and
// the integration snippets are written from (lib/io), and what `rigcal regress` compares.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "rigcal/core/se3.h"
#include "rigcal/version.h"

namespace rigcal {

enum class CalibrationStatus { kOk, kDegenerate, kNotConverged };

inline const char* toString(CalibrationStatus s) {
  switch (s) {
    case CalibrationStatus::kOk: return "ok";
    case CalibrationStatus::kDegenerate: return "degenerate";
    case CalibrationStatus::kNotConverged: return "not_converged";
  }
  return "unknown";
}

/// Weakest direction of a lidar's marginal information (DESIGN.md "Observability").
struct Observability {
  Vec6 weakest_direction = Vec6::Zero();  ///< unit 6-vector in the [rx ry rz tx ty tz] tangent
  double weakest_stddev = 0.0;            ///< 1-sigma along it [rad or m, see is_rotation]
  bool weakest_is_rotation = false;       ///< whether the direction is mostly rotation
  bool ok = true;                         ///< every 1-sigma within the configured limits
  std::string description;                ///< in words, e.g. "translation along z is constrained to +-8 mm"
  /// Axes whose 1-sigma exceeds the limits, e.g. {"translation x", "yaw"}: what the capture could
  /// not observe.
  std::vector<std::string> weak_axes;
};

struct LidarResult {
  std::string name;
  SE3 T_base_lidar = SE3::Identity();
  SE3 T_base_lidar_initial = SE3::Identity();
  /// 6x6 of [rx ry rz tx ty tz], left [+] in the base frame: the covering of the point-noise
  /// forms (covariance.h ExtrinsicCovariance), the jackknife and the association spread, plus the
  /// consider term (docs/algorithms.md "Reported covariance"); the point-noise covering alone
  /// when the uncertainty step is off.
  Mat6 covariance = Mat6::Zero();
  Mat6 covariance_laplace = Mat6::Zero();  ///< 2 sigma^2 H^-1 form, poses marginalised first
  /// The terms (zero when not measured): the covering of the Laplace and sandwich forms, the
  /// keyframe-block jackknife, the association spread, the consider term of the range intrinsics.
  Mat6 covariance_point_noise = Mat6::Zero();
  Mat6 covariance_jackknife = Mat6::Zero();
  Mat6 covariance_association = Mat6::Zero();
  Mat6 covariance_consider = Mat6::Zero();
  /// The term that dominates `covariance`: "point noise", "association", "scan-to-scan
  /// variation" or "sensor intrinsics" (empty for the base lidar).
  std::string limited_by;
  Observability observability;
  double residual_rms_m_before = 0.0;
  double residual_rms_m = 0.0;             ///< after
  double noise_sigma_m = 0.0;              ///< used noise level (given or estimated)
  bool noise_estimated = false;
  int features = 0;
  std::int64_t points = 0;
  int scans = 0;
};

/// Relative extrinsic between two lidars, T_a_b = T_base_a^-1 T_base_b, with covariance.
struct LidarPairResult {
  std::string a, b;
  SE3 T_a_b = SE3::Identity();
  Mat6 covariance = Mat6::Zero();          ///< of T_a_b's left [+] in frame a
  int shared_features = 0;
};

/// One row of the run's time per stage. A name "<stage> / <part>" is a part of the stage before
/// it (e.g. "initial extrinsics / odometry"): its time is inside that stage's, so totals skip it.
struct StageTiming {
  std::string name;
  double seconds = 0.0;

  bool isPart() const { return name.find(" / ") != std::string::npos; }
  /// The name for a table: a part as "  / <part>", under its stage.
  std::string tableName() const { return isPart() ? "  / " + name.substr(name.find(" / ") + 3) : name; }
};

/// The run's time: the sum over the stages, parts left out [s].
inline double totalSeconds(const std::vector<StageTiming>& stages) {
  double s = 0.0;
  for (const StageTiming& t : stages)
    if (!t.isPart()) s += t.seconds;
  return s;
}

struct StageHistory {
  std::string name;                        ///< e.g. "round 1 / joint"
  std::vector<double> cost;                ///< cost after each accepted step [m^2]
  int iterations = 0;
  std::string termination;
  double seconds = 0.0;                    ///< wall time of the stage (its association + solve) [s]
};

/// Crispness of the merged map (all points of every lidar and keyframe) at one set of extrinsics
/// on the result's poses (pipeline/map_quality.h): the real-data accuracy measure.
struct MapQuality {
  std::string extrinsics;             ///< "result", "initial" or "reference"
  int planes = 0;                     ///< planar voxels seen by two or more lidars
  double median_thickness_m = 0.0;    ///< median RMS thickness of those planes [m]
  double rms_thickness_m = 0.0;       ///< RMS over those planes of their RMS thickness [m]
  std::int64_t occupied_cells = 0;    ///< occupied cells of the merged map
};

struct MapQualityReport {
  double plane_voxel_m = 0.0;         ///< edge of the plane voxels [m] (0: not computed)
  double cell_m = 0.0;                ///< edge of the occupancy cells [m]
  std::string reference;              ///< file the "reference" extrinsics came from ("" if none)
  std::vector<MapQuality> entries;    ///< result first, then initial, then reference
};

struct CalibrationResult {
  std::string rigcal_version = RIGCAL_VERSION;
  CalibrationStatus status = CalibrationStatus::kOk;
  std::string base_lidar;
  std::vector<LidarResult> lidars;         ///< base first
  std::vector<LidarPairResult> pairs;
  std::vector<std::int64_t> keyframe_stamps_ns;
  std::vector<SE3> T_W_B;                  ///< optimised base poses per keyframe
  double map_thickness_m_before = 0.0;     ///< RMS point-to-plane distance over all features
  double map_thickness_m_after = 0.0;
  double cost_initial = 0.0, cost_final = 0.0;
  int iterations = 0;
  std::vector<StageTiming> runtime;        ///< per stage [s]
  std::vector<StageHistory> history;
  std::vector<std::string> warnings;
  /// Co-visibility: features shared by lidar a and b (symmetric, diagonal = features of a).
  Eigen::MatrixXi covisibility;
  /// Per-feature RMS thickness [m] before and after, for the histogram.
  std::vector<double> thickness_before_m, thickness_after_m;
  std::map<std::string, std::string> config_echo;  ///< resolved config, key -> value, for the report
  MapQualityReport map;                    ///< merged-map crispness (empty entries: not computed)
};

}  // namespace rigcal

// The calibration config (DESIGN.md "Config"): plain settings structs with in-class defaults (the
// only place a default lives) and the YAML loader that fills them. Every key, its unit and its
// default is documented in configs/default.yaml and docs/config.md.
//
// Contract keys (scripts write them): data, base_lidar, lidars.<name>.initial_extrinsic
// {translation_m, rpy_deg} | auto, lidars.<name>.noise {range_sigma_m, angle_sigma_deg},
// lidars.<name>.{min_range_m, max_range_m}, capture {mode, time_field, time_unit}.
//
// Errors: rigcal::Error(kConfig) "<file>:<line>: <key.path>: <what was expected, what was found>",
// for unknown keys, wrong types, out-of-range values and missing required keys.
//
// Adding a section (association, solver, output, ...): add its settings struct (with defaults) as a
// member of Config, and one bind function in config.cpp that names each key; keys absent from the
// file keep the struct's defaults, unknown keys stay errors.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "core/covariance_terms.h"
#include "core/se3.h"
#include "io/point_file.h"

namespace rigcal {

/// Per-lidar point noise (DESIGN.md "Covariance"): range noise along the ray, angular across it.
struct LidarNoiseSettings {
  double range_sigma_m = 0.02;     ///< s_r [m]
  double angle_sigma_deg = 0.05;   ///< s_a [deg]
};

struct LidarSettings {
  std::string name;
  /// T_B_L initial guess; nullopt = estimate it (key absent or `initial_extrinsic: auto`).
  /// The base lidar's is the identity.
  std::optional<SE3> initial_extrinsic;
  /// Point noise; nullopt = estimate it from the residuals.
  std::optional<LidarNoiseSettings> noise;
  double min_range_m = 0.3;    ///< points nearer are dropped (rig self-hits) [m]
  double max_range_m = 200.0;  ///< points farther are dropped [m]
};

enum class CaptureMode { kSweep, kStatic };

struct CaptureSettings {
  CaptureMode mode = CaptureMode::kSweep;  ///< sweep: the rig moves; static: one keyframe
  /// Per-point time field: "" = auto (t, time, timestamp, offset_time), "none" = ignore time.
  std::string time_field;
  double time_unit_s = 1.0;  ///< seconds per unit of the time field (key `time_unit`: s|ms|us|ns) [s]
  TimeReference time_reference = TimeReference::kAuto;  ///< auto | relative | absolute
  std::size_t min_valid_points = 100;  ///< a scan with fewer valid points is an input error [points]
};

struct KeyframeSettings {
  double angle_deg = 10.0;   ///< a new keyframe after this much base rotation [deg]
  double distance_m = 0.5;   ///< ... or this much base travel [m]
  /// Stop-and-go capture: one keyframe per stop (scans between stops are skipped).
  bool stop_and_go = false;
  double still_angle_deg = 0.2;   ///< consecutive scans closer than this are one stop [deg]
  double still_distance_m = 0.02; ///< ... and closer than this [m]
};

struct Config {
  std::string source_path;   ///< the config file read ("" for a default-constructed config)
  std::string data_dir;      ///< key `data`, resolved against the config file's folder
  std::string base_lidar;    ///< key `base_lidar`
  std::vector<LidarSettings> lidars;  ///< key `lidars`, in file order
  CaptureSettings capture;
  KeyframeSettings keyframes;
  /// Key `uncertainty`: the measured covariance terms (docs/config.md).
  UncertaintySettings uncertainty;
  /// Keys uncertainty.max_stddev_rotation_deg / max_stddev_translation_m: a lidar is `ok` only
  /// when every 1-sigma of its reported covariance is within these [deg], [m].
  double max_stddev_rotation_deg = 0.1;
  double max_stddev_translation_m = 0.01;
  int threads = 0;           ///< worker threads; 0 = all hardware threads

  /// The lidar named `name`, or nullptr.
  const LidarSettings* lidar(const std::string& name) const;
  /// The reader options for one lidar's scans (time field and unit, ranges, min points).
  ReadOptions readOptions(const std::string& lidar_name) const;
};

/// Loads and validates a config file. Throws rigcal::Error (kConfig) naming file, line and key.
Config loadConfig(const std::string& path);

/// The same from YAML text; `source_name` names it in errors and `base_dir` resolves `data`.
Config parseConfig(const std::string& yaml_text, const std::string& source_name, const std::string& base_dir);

/// The resolved config as YAML (every key, defaults filled in), for echoing and for results files.
std::string dumpConfig(const Config& config);

}  // namespace rigcal

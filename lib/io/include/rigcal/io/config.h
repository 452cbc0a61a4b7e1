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
// Sections solver, association, initial_guess, trajectory, covariance and uncertainty fill the
// CalibrateSettings structs (io::calibrateSettings), section check the thresholds of `rigcal check`
// (CheckThresholds); after its keys are read each (sub)section's struct isValid is
// called, so a cross-field rule is a config error naming the section.
//
// Adding a section: add its settings struct (with defaults) as a member of Config, and one bind
// function in config.cpp that names each key; keys absent from the file keep the struct's
// defaults, unknown keys stay errors.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "rigcal/core/calibrate_settings.h"
#include "rigcal/core/capture.h"
#include "rigcal/core/se3.h"
#include "rigcal/core/settings/check_settings.h"
#include "rigcal/io/point_file.h"

namespace rigcal {

struct LidarSettings {
  std::string name;
  /// T_B_L initial guess; nullopt = estimate it (key absent or `initial_extrinsic: auto`).
  /// The base lidar's is the identity.
  std::optional<SE3> initial_extrinsic;
  /// Point noise; nullopt = estimate it from the residuals.
  std::optional<LidarNoiseSettings> noise;
  double min_range_m = 0.3;    ///< points nearer are dropped (rig self-hits) [m]
  double max_range_m = 200.0;  ///< points farther are dropped [m]
  /// Key `topic`: the lidar's PointCloud2 / livox CustomMsg topic when `data` is a ROS bag.
  std::string topic;
};

struct CaptureSettings {
  CaptureMode mode = CaptureMode::kSweep;  ///< sweep: the rig moves; static: one keyframe
  /// Per-point time field: "" = auto (t, time, timestamp, offset_time), "none" = ignore time.
  std::string time_field;
  double time_unit_s = 1.0;  ///< seconds per unit of the time field (key `time_unit`: s|ms|us|ns) [s]
  TimeReference time_reference = TimeReference::kAuto;  ///< auto | relative | absolute
  std::size_t min_valid_points = 100;  ///< a scan with fewer valid points is an input error [points]
};

struct Config {
  std::string source_path;   ///< the config file read ("" for a default-constructed config)
  std::string data_dir;      ///< key `data` (a sweep directory), resolved against the config file's folder;
                             ///< for ROS bags the folder of the first bag
  /// Key `data` as one ROS bag or a list of them (.mcap, .db3, .bag, rosbag2 folders), resolved;
  /// empty for a sweep directory.
  std::vector<std::string> bags;
  /// Key `poses`: a TUM file of initial base poses; "" = the sweep directory's poses.txt if any.
  std::string poses_path;
  /// Key `poses_topic`, ROS bags only: a geometry_msgs/PoseStamped or nav_msgs/Odometry topic whose
  /// poses tell stop detection still from moving (Capture::motion_poses); "" = none.
  std::string poses_topic;
  std::string base_lidar;    ///< key `base_lidar`
  std::vector<LidarSettings> lidars;  ///< key `lidars`, in file order
  CaptureSettings capture;
  KeyframeSettings keyframes;
  ScheduleSettings solver;          ///< section `solver`: rounds, stages, LM, robust weights
  VoxelSettings association;        ///< section `association`: voxel association and its schedule
  InitialGuessSettings initial_guess;  ///< section `initial_guess`: automatic initial extrinsics
  RigOdometrySettings trajectory;   ///< section `trajectory`: initial base trajectory without poses.txt
  CovarianceSettings covariance;    ///< section `covariance`: limits of a trustworthy extrinsic
  UncertaintySettings uncertainty;  ///< section `uncertainty`: the covariance terms measured on the capture
  CheckThresholds check;            ///< section `check`: what `rigcal check` requires of a capture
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

// Integration snippets of a calibration: the extrinsics T_base_lidar as
//  - a URDF snippet: one link per lidar, a fixed joint from the base lidar's link to each other one
//    (<origin xyz rpy>, rpy = fixed-axis roll-pitch-yaw, R = Rz(yaw) Ry(pitch) Rx(roll), radians);
//  - a ROS 2 Python launch file with one tf2_ros static_transform_publisher per non-base lidar
//    (named arguments --x --y --z --qx --qy --qz --qw --frame-id --child-frame-id, ROS 2 Humble+);
//  - an Autoware-style sensor_kit_calibration.yaml: <base lidar frame>: {<lidar frame>: {x, y, z,
//    roll, pitch, yaw}} in metres and radians, one entry per non-base lidar.
// Frame names are the lidar names with IntegrationSettings' prefix and suffix.
#pragma once

#include <string>
#include <vector>

#include "rigcal/core/calibration_result.h"

namespace rigcal::io {

struct IntegrationSettings {
  std::string frame_prefix;          ///< prepended to every lidar name to make its frame/link name
  std::string frame_suffix;          ///< appended, e.g. "_base_link" for Autoware's naming
  std::string robot_name = "rigcal_lidars";  ///< URDF <robot name>
  /// True when robot_name is not empty and no name part holds white space (frame names are one
  /// token in URDF, launch arguments and YAML keys); else false with the field in *why.
  bool isValid(std::string* why = nullptr) const;
};

/// Frame (link) name of a lidar under the settings.
std::string frameName(const std::string& lidar, const IntegrationSettings& settings);

std::string urdfText(const CalibrationResult& result, const IntegrationSettings& settings = {});
std::string ros2LaunchText(const CalibrationResult& result, const IntegrationSettings& settings = {});
std::string autowareCalibrationText(const CalibrationResult& result, const IntegrationSettings& settings = {});

/// File names inside OUT.
inline constexpr const char* kUrdfFile = "lidars.urdf";
inline constexpr const char* kLaunchFile = "static_transforms.launch.py";
inline constexpr const char* kAutowareFile = "sensor_kit_calibration.yaml";

/// Writes the three files into an existing directory; returns the paths written. Throws
/// rigcal::Error (kData) when a file cannot be written.
std::vector<std::string> writeIntegrationFiles(const CalibrationResult& result, const std::string& out_dir,
                                               const IntegrationSettings& settings = {});

}  // namespace rigcal::io

// isValid of the output settings (integration snippets, report, OutputSettings), in the
// SettingsCheck style of every settings struct.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>

#include "rigcal/core/settings/settings_check.h"
#include "rigcal/io/integration_io.h"
#include "rigcal/io/outputs.h"
#include "rigcal/io/report.h"

namespace rigcal::io {

using detail::SettingsCheck;

namespace {

bool oneToken(const std::string& s) {
  return std::none_of(s.begin(), s.end(), [](unsigned char c) { return std::isspace(c) || std::iscntrl(c); });
}

}  // namespace

bool IntegrationSettings::isValid(std::string* why) const {
  return SettingsCheck(why)
      .rule(!robot_name.empty(), "robot_name", "must not be empty")
      .rule(oneToken(robot_name), "robot_name", "must not hold white space (is '" + robot_name + "')")
      .rule(oneToken(frame_prefix), "frame_prefix", "must not hold white space (is '" + frame_prefix + "')")
      .rule(oneToken(frame_suffix), "frame_suffix", "must not hold white space (is '" + frame_suffix + "')")
      .ok();
}

bool ReportSettings::isValid(std::string* why) const {
  return SettingsCheck(why)
      .require(map_image_width_px >= 16 && map_image_width_px <= 10000, "map_image_width_px", "in [16, 10000]",
               map_image_width_px)
      .require(map_image_max_height_px >= 16 && map_image_max_height_px <= 10000, "map_image_max_height_px",
               "in [16, 10000]", map_image_max_height_px)
      .require(plane_voxel_m > 0.0 && std::isfinite(plane_voxel_m), "plane_voxel_m", "> 0", plane_voxel_m)
      .require(zoom_planes >= 0, "zoom_planes", ">= 0", zoom_planes)
      .require(min_points_per_lidar >= 3, "min_points_per_lidar", ">= 3", min_points_per_lidar)
      .require(max_plane_ratio > 0.0 && max_plane_ratio <= 1.0, "max_plane_ratio", "in (0, 1]", max_plane_ratio)
      .require(histogram_bins >= 1, "histogram_bins", ">= 1", histogram_bins)
      .ok();
}

bool OutputSettings::isValid(std::string* why) const {
  return SettingsCheck(why).nested(integration, "integration").nested(report, "report").ok();
}

}  // namespace rigcal::io

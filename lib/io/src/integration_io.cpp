#include "rigcal/io/integration_io.h"

#include <cctype>
#include <filesystem>
#include <fstream>

#include "rigcal/core/error.h"
#include "markup_escape.h"
#include "rigcal/io/number_text.h"

namespace rigcal::io {

namespace {

std::string xmlEscape(const std::string& s) { return escapeMarkup(s, /*apostrophe=*/true); }

/// A Python string literal (single quotes, backslash escapes).
std::string pyString(const std::string& s) {
  std::string out = "'";
  for (const char c : s) {
    if (c == '\\' || c == '\'') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "'";
}

/// A ROS node name: letters, digits and underscores only.
std::string nodeName(const std::string& s) {
  std::string out;
  for (const char c : s) out += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return out;
}

std::string joined(const Vec3& v) { return numberText(v.x()) + " " + numberText(v.y()) + " " + numberText(v.z()); }

void writeText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw Error(ErrorKind::kData, path, "cannot write the integration file");
}

}  // namespace

std::string frameName(const std::string& lidar, const IntegrationSettings& settings) {
  return settings.frame_prefix + lidar + settings.frame_suffix;
}

std::string urdfText(const CalibrationResult& r, const IntegrationSettings& s) {
  std::string out = "<?xml version=\"1.0\"?>\n";
  out += "<!-- rigcal " + xmlEscape(r.rigcal_version) + ", status " + toString(r.status) +
         ". Fixed joints from the base lidar link; origin = T_base_lidar (xyz in m, rpy in rad, "
         "R = Rz(yaw) Ry(pitch) Rx(roll)). Paste the links and joints into your robot. -->\n";
  out += "<robot name=\"" + xmlEscape(s.robot_name) + "\">\n";
  for (const LidarResult& l : r.lidars) out += "  <link name=\"" + xmlEscape(frameName(l.name, s)) + "\"/>\n";
  const std::string parent = frameName(r.base_lidar, s);
  for (const LidarResult& l : r.lidars) {
    if (l.name == r.base_lidar) continue;
    const std::string child = frameName(l.name, s);
    out += "  <joint name=\"" + xmlEscape(parent + "_to_" + child) + "\" type=\"fixed\">\n";
    out += "    <parent link=\"" + xmlEscape(parent) + "\"/>\n";
    out += "    <child link=\"" + xmlEscape(child) + "\"/>\n";
    out += "    <origin xyz=\"" + joined(l.T_base_lidar.translation()) + "\" rpy=\"" +
           joined(rpyFromRotation(l.T_base_lidar.rotation())) + "\"/>\n";
    out += "  </joint>\n";
  }
  return out + "</robot>\n";
}

std::string ros2LaunchText(const CalibrationResult& r, const IntegrationSettings& s) {
  std::string out =
      "# rigcal " + r.rigcal_version + ", status " + toString(r.status) +
      ": static transforms T_base_lidar (parent = base lidar frame, child = lidar frame).\n"
      "# Run: ros2 launch " + std::string(kLaunchFile) + "\n"
      "from launch import LaunchDescription\n"
      "from launch_ros.actions import Node\n\n\n"
      "def generate_launch_description():\n"
      "    return LaunchDescription([\n";
  const std::string parent = frameName(r.base_lidar, s);
  for (const LidarResult& l : r.lidars) {
    if (l.name == r.base_lidar) continue;
    const std::string child = frameName(l.name, s);
    Eigen::Quaterniond q(l.T_base_lidar.rotation());
    q.normalize();
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    const Vec3 t = l.T_base_lidar.translation();
    out += "        Node(\n";
    out += "            package='tf2_ros',\n";
    out += "            executable='static_transform_publisher',\n";
    out += "            name=" + pyString(nodeName("rigcal_" + parent + "_to_" + child)) + ",\n";
    out += "            arguments=['--x', '" + numberText(t.x()) + "', '--y', '" + numberText(t.y()) + "', '--z', '" +
           numberText(t.z()) + "',\n";
    out += "                       '--qx', '" + numberText(q.x()) + "', '--qy', '" + numberText(q.y()) + "', '--qz', '" +
           numberText(q.z()) + "', '--qw', '" + numberText(q.w()) + "',\n";
    out += "                       '--frame-id', " + pyString(parent) + ", '--child-frame-id', " + pyString(child) +
           "],\n";
    out += "        ),\n";
  }
  return out + "    ])\n";
}

std::string autowareCalibrationText(const CalibrationResult& r, const IntegrationSettings& s) {
  std::string out = "# rigcal " + r.rigcal_version + ", status " + std::string(toString(r.status)) +
                    ": T_base_lidar per non-base lidar under the base lidar's frame; x y z in m, roll pitch yaw in rad, "
                    "R = Rz(yaw) Ry(pitch) Rx(roll)\n";
  out += yamlKey(frameName(r.base_lidar, s)) + ":\n";
  for (const LidarResult& l : r.lidars) {
    if (l.name == r.base_lidar) continue;
    const Vec3 t = l.T_base_lidar.translation();
    const Vec3 rpy = rpyFromRotation(l.T_base_lidar.rotation());
    out += "  " + yamlKey(frameName(l.name, s)) + ":\n";
    const char* keys[] = {"x", "y", "z", "roll", "pitch", "yaw"};
    const double values[] = {t.x(), t.y(), t.z(), rpy.x(), rpy.y(), rpy.z()};
    for (int i = 0; i < 6; ++i) out += "    " + std::string(keys[i]) + ": " + numberText(values[i]) + "\n";
  }
  return out;
}

std::vector<std::string> writeIntegrationFiles(const CalibrationResult& r, const std::string& out_dir,
                                               const IntegrationSettings& s) {
  if (std::string why; !s.isValid(&why)) throw Error(ErrorKind::kUsage, "invalid settings: " + why);
  const std::filesystem::path dir(out_dir);
  const std::vector<std::pair<std::string, std::string>> files = {
      {(dir / kUrdfFile).string(), urdfText(r, s)},
      {(dir / kLaunchFile).string(), ros2LaunchText(r, s)},
      {(dir / kAutowareFile).string(), autowareCalibrationText(r, s)}};
  std::vector<std::string> written;
  for (const auto& [path, text] : files) {
    writeText(path, text);
    written.push_back(path);
  }
  return written;
}

}  // namespace rigcal::io

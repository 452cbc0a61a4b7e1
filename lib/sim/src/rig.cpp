#include "rigcal/sim/rig.h"

#include <algorithm>
#include <cmath>

namespace rigcal::sim {

namespace {
constexpr double kDeg = M_PI / 180.0;

SE3 extrinsic(const Vec3& t_m, const Vec3& rpy_deg) {
  return makeSE3(rotationFromRpy(rpy_deg * kDeg), t_m);
}

RigLidar lidar(const std::string& name, const LidarModel& model, const SE3& T_B_L, double offset) {
  RigLidar l;
  l.name = name;
  l.model = model;
  l.T_B_L = T_B_L;
  l.clock_offset_s = offset;
  return l;
}
}  // namespace

int Rig::index(const std::string& lidar_name) const {
  for (std::size_t i = 0; i < lidars.size(); ++i) {
    if (lidars[i].name == lidar_name) return static_cast<int>(i);
  }
  return -1;
}

namespace {

/// What makes the rig unusable, empty when nothing does.
std::string rigProblem(const Rig& rig) {
  if (rig.lidars.empty()) return "rig '" + rig.name + "' has no lidars";
  const int b = rig.index(rig.base_lidar);
  if (b < 0) return "base_lidar '" + rig.base_lidar + "' is not one of the rig's lidars";
  if (!rig.lidars[static_cast<std::size_t>(b)].T_B_L.isApprox(SE3::Identity(), 1e-12)) {
    return "the base lidar's extrinsic must be identity";
  }
  for (std::size_t i = 0; i < rig.lidars.size(); ++i) {
    const RigLidar& l = rig.lidars[i];
    if (l.name.empty()) return "a lidar has no name";
    if (rig.index(l.name) != static_cast<int>(i)) return "lidar name '" + l.name + "' is used twice";
    const LidarModel& m = l.model;
    if (m.kind == LidarKind::kSpinning && (m.vertical_angles_deg.empty() || m.azimuth_resolution_deg <= 0)) {
      return "lidar '" + l.name + "': a spinning model needs vertical angles and an azimuth resolution > 0";
    }
    if (m.kind == LidarKind::kRosette && (m.point_rate_hz <= 0 || m.fov_h_deg <= 0 || m.fov_v_deg <= 0)) {
      return "lidar '" + l.name + "': a rosette model needs point_rate_hz and fields of view > 0";
    }
    if (m.scan_period_s <= 0 || m.min_range_m < 0 || m.max_range_m <= m.min_range_m) {
      return "lidar '" + l.name + "': need scan_period_s > 0 and 0 <= min_range_m < max_range_m";
    }
    if (l.clock_offset_s < 0 || l.clock_offset_s >= m.scan_period_s) {
      return "lidar '" + l.name + "': clock_offset_s must be in [0, scan_period_s)";
    }
    if (m.noise.range_sigma_m < 0 || m.noise.angle_sigma_deg < 0 || m.noise.dropout < 0 ||
        m.noise.dropout >= 1) {
      return "lidar '" + l.name + "': noise sigmas must be >= 0 and dropout in [0, 1)";
    }
  }
  return "";
}

}  // namespace

bool Rig::isValid(std::string* why) const {
  const std::string problem = rigProblem(*this);
  if (why) *why = problem;
  return problem.empty();
}

Rig selectLidars(const Rig& rig, const std::string& base_lidar, const std::vector<std::string>& exclude,
                 std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return Rig{};
  };
  for (const std::string& e : exclude)
    if (rig.index(e) < 0) return fail("no lidar '" + e + "' in rig '" + rig.name + "' to exclude");
  const std::string base = base_lidar.empty() ? rig.base_lidar : base_lidar;
  const int b = rig.index(base);
  if (b < 0) return fail("no lidar '" + base + "' in rig '" + rig.name + "' to use as base");
  if (std::find(exclude.begin(), exclude.end(), base) != exclude.end())
    return fail("the base lidar '" + base + "' cannot be excluded");
  const RigLidar& nb = rig.lidars[static_cast<std::size_t>(b)];
  const SE3 T_newB_B = nb.T_B_L.inverse();
  Rig out;
  out.name = rig.name;
  out.base_lidar = base;
  for (const RigLidar& l : rig.lidars) {
    if (std::find(exclude.begin(), exclude.end(), l.name) != exclude.end()) continue;
    RigLidar r = l;
    r.T_B_L = l.name == base ? SE3::Identity() : SE3(T_newB_B * l.T_B_L);
    double offset = l.clock_offset_s - nb.clock_offset_s;
    if (offset < 0.0) offset += l.model.scan_period_s;
    r.clock_offset_s = l.name == base ? 0.0 : std::clamp(offset, 0.0, std::nextafter(l.model.scan_period_s, 0.0));
    out.lidars.push_back(r);
  }
  if (error) error->clear();
  return out;
}

Rig builtinRig(const std::string& name) {
  Rig rig;
  rig.name = name;
  if (name == "car-roof-4") {
    // Resolutions are decimated from the real units (HDL-32E 0.16 deg, VLP-16 0.2 deg, AVIA
    // 240 kHz) so a 24-stop sweep stays small enough to commit.
    LidarModel top = spinningLidar(32, -30.67, 10.67, 0.6);
    top.noise = {0.015, 0.02, 0.02};
    LidarModel side = spinningLidar(16, -15.0, 15.0, 0.8);
    side.noise = {0.02, 0.03, 0.02};
    LidarModel rear = aviaLidar();
    rear.point_rate_hz = 60000;
    rear.noise = {0.02, 0.02, 0.02};
    rig.base_lidar = "top";
    rig.lidars = {
        lidar("top", top, SE3::Identity(), 0.0),
        lidar("left", side, extrinsic({0.25, 0.78, -0.32}, {1.5, 32.0, 88.0}), 0.013),
        lidar("right", side, extrinsic({0.20, -0.80, -0.30}, {-1.0, 30.0, -91.0}), 0.027),
        lidar("rear", rear, extrinsic({-1.60, 0.05, -0.50}, {0.5, 15.0, 179.0}), 0.041),
    };
  } else if (name == "mid100-avia") {
    // Three 38.4 deg units 30.4 deg apart in yaw (8 deg overlap between neighbours) and an AVIA
    // looking left that overlaps mid_left only.
    const LidarModel mid = mid40Lidar();
    const LidarModel avia = aviaLidar();
    rig.base_lidar = "mid_center";
    rig.lidars = {
        lidar("mid_center", mid, SE3::Identity(), 0.0),
        lidar("mid_left", mid, extrinsic({0.02, 0.06, 0.0}, {0.3, -0.4, 30.4}), 0.021),
        lidar("mid_right", mid, extrinsic({0.02, -0.06, 0.01}, {-0.2, 0.5, -30.4}), 0.047),
        lidar("avia", avia, extrinsic({-0.10, 0.20, 0.12}, {1.0, 2.0, 72.0}), 0.063),
    };
  } else {
    rig.name.clear();
  }
  return rig;
}

}  // namespace rigcal::sim

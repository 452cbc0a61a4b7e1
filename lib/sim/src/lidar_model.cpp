#include "rigcal/sim/lidar_model.h"

#include <cmath>

namespace rigcal::sim {

namespace {
constexpr double kDeg = M_PI / 180.0;

void spinningBeams(const LidarModel& m, std::vector<Beam>& beams) {
  const int n_az = std::max(1, static_cast<int>(std::lround(360.0 / m.azimuth_resolution_deg)));
  std::vector<double> ce, se;
  for (double el : m.vertical_angles_deg) {
    ce.push_back(std::cos(el * kDeg));
    se.push_back(std::sin(el * kDeg));
  }
  beams.reserve(static_cast<std::size_t>(n_az) * ce.size());
  for (int a = 0; a < n_az; ++a) {
    const double az = 2.0 * M_PI * a / n_az;
    const double dt = m.scan_period_s * a / n_az;
    const double ca = std::cos(az), sa = std::sin(az);
    for (std::size_t c = 0; c < ce.size(); ++c) {
      beams.push_back({Vec3(ce[c] * ca, ce[c] * sa, se[c]), dt});
    }
  }
}

// Two counter-rotating prisms deflect the beam by equal angles; their sum traces a rosette
// whose petals all pass through the boresight, and (u, w) stays inside the unit disc.
void rosetteBeams(const LidarModel& m, double scan_start_s, std::vector<Beam>& beams) {
  const int n = std::max(1, static_cast<int>(std::lround(m.point_rate_hz * m.scan_period_s)));
  beams.reserve(static_cast<std::size_t>(n));
  const double w1 = 2.0 * M_PI * m.prism_rate_hz, w2 = w1 * m.prism_ratio;
  for (int i = 0; i < n; ++i) {
    const double dt = m.scan_period_s * i / n;
    const double t = scan_start_s + dt;
    const double u = 0.5 * (std::cos(w1 * t) + std::cos(w2 * t));
    const double w = 0.5 * (std::sin(w1 * t) + std::sin(w2 * t));
    Vec3 d;
    if (m.fov_shape == FovShape::kCircular) {
      const double off = std::hypot(u, w) * 0.5 * m.fov_h_deg * kDeg;  // angle from boresight
      const double psi = std::atan2(w, u);
      d = Vec3(std::cos(off), std::sin(off) * std::cos(psi), std::sin(off) * std::sin(psi));
    } else {
      const double h = u * 0.5 * m.fov_h_deg * kDeg, v = w * 0.5 * m.fov_v_deg * kDeg;
      d = Vec3(std::cos(v) * std::cos(h), std::cos(v) * std::sin(h), std::sin(v));
    }
    beams.push_back({d, dt});
  }
}
}  // namespace

std::vector<Beam> scanBeams(const LidarModel& model, double scan_start_s) {
  std::vector<Beam> beams;
  if (model.kind == LidarKind::kSpinning) {
    spinningBeams(model, beams);
  } else {
    rosetteBeams(model, scan_start_s, beams);
  }
  return beams;
}

LidarModel spinningLidar(int channels, double lowest_deg, double highest_deg,
                         double azimuth_resolution_deg) {
  LidarModel m;
  m.kind = LidarKind::kSpinning;
  for (int c = 0; c < channels; ++c) {
    m.vertical_angles_deg.push_back(
        channels == 1 ? lowest_deg : lowest_deg + (highest_deg - lowest_deg) * c / (channels - 1));
  }
  m.azimuth_resolution_deg = azimuth_resolution_deg;
  return m;
}

LidarModel mid40Lidar() {
  LidarModel m;
  m.kind = LidarKind::kRosette;
  m.fov_shape = FovShape::kCircular;
  m.fov_h_deg = m.fov_v_deg = 38.4;
  m.point_rate_hz = 100000;
  m.min_range_m = 1.0;
  m.max_range_m = 260.0;
  m.noise = {0.02, 0.05, 0.0};
  return m;
}

LidarModel aviaLidar() {
  LidarModel m = mid40Lidar();
  m.fov_shape = FovShape::kRectangular;
  m.fov_h_deg = 70.4;
  m.fov_v_deg = 77.2;
  m.point_rate_hz = 240000;
  m.max_range_m = 190.0;
  return m;
}

std::string lidarKindName(LidarKind kind) {
  return kind == LidarKind::kSpinning ? "spinning" : "rosette";
}

bool parseLidarKind(const std::string& name, LidarKind* kind) {
  if (name == "spinning") {
    *kind = LidarKind::kSpinning;
  } else if (name == "rosette") {
    *kind = LidarKind::kRosette;
  } else {
    return false;
  }
  return true;
}

}  // namespace rigcal::sim

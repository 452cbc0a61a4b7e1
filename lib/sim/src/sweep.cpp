#include "rigcal/sim/sweep.h"

#include <algorithm>
#include <cmath>

#include "rigcal/sim/random.h"

namespace rigcal::sim {

namespace {
constexpr double kDeg = M_PI / 180.0;

SE3 yawPose(double yaw_rad, const Vec3& p) {
  return makeSE3(rotationFromRpy(Vec3(0.0, 0.0, yaw_rad)), p);
}
}  // namespace

Trajectory::Trajectory(const SweepSettings& settings, std::uint64_t seed) : settings_(settings) {
  Rng rng(mixSeed(seed, 0x7a3e11));
  const double a = settings_.wobble_deg * kDeg;
  for (int k = 0; k < std::max(stopCount(), 0); ++k) {
    const double roll = rng.uniform(-a, a);
    const double pitch = rng.uniform(-a, a);
    stop_wobble_rpy_.emplace_back(roll, pitch, 0.0);
  }
  wobble_phase_[0] = rng.uniform(0.0, 2.0 * M_PI);
  wobble_phase_[1] = rng.uniform(0.0, 2.0 * M_PI);
}

int Trajectory::stopCount() const {
  return settings_.stop_angles_deg.empty() ? settings_.stops : static_cast<int>(settings_.stop_angles_deg.size());
}

double Trajectory::stopYawDeg(int k) const {
  const SweepSettings& s = settings_;
  if (!s.stop_angles_deg.empty()) return s.stop_angles_deg[static_cast<std::size_t>(k)] - s.stop_angles_deg.front();
  return k * s.sweep_angle_deg / std::max(s.stops, 1);
}

std::vector<double> stopAnglesWithGap(int stops, double step_deg, double gap_deg, int gap_after) {
  if (stops < 2 || step_deg <= 0.0 || gap_deg <= 0.0 || gap_after < 0 || gap_after > stops - 2) return {};
  std::vector<double> angles = {0.0};
  for (int k = 1; k < stops; ++k) angles.push_back(angles.back() + (k == gap_after + 1 ? gap_deg : step_deg));
  return angles;
}

double Trajectory::stillDuration(int k) const {
  const SweepSettings& s = settings_;
  if (!s.record_between_stops || k + 1 >= stopCount()) return s.stop_interval_s;
  return s.stop_interval_s - s.move_s;
}

double Trajectory::duration() const {
  const SweepSettings& s = settings_;
  switch (s.mode) {
    case SweepMode::kStopAndGo: return stopCount() * s.stop_interval_s;
    case SweepMode::kContinuous: return s.sweep_angle_deg / s.rate_deg_s;
    case SweepMode::kVehicleLoop: return s.sweep_angle_deg * kDeg * s.loop_radius_m / s.loop_speed_m_s;
  }
  return 0.0;
}

std::int64_t Trajectory::stampNs(double t_s) const {
  return settings_.start_stamp_ns + static_cast<std::int64_t>(std::llround(t_s * 1e9));
}

double Trajectory::timeOf(std::int64_t stamp_ns) const {
  return static_cast<double>(stamp_ns - settings_.start_stamp_ns) * 1e-9;
}

SE3 Trajectory::T_S_B(double t_s) const {
  const SweepSettings& s = settings_;
  const SE3 T_S_B0 = yawPose(s.start_yaw_deg * kDeg, s.start_position_m);
  // Smooth wobble of the continuous modes: two sines with periods a third and a half of the sweep.
  const double T = std::max(duration(), 1e-9);
  const double a = s.wobble_deg * kDeg;
  const Vec3 smooth_wobble(a * std::sin(2.0 * M_PI * 3.0 * t_s / T + wobble_phase_[0]),
                           a * std::sin(2.0 * M_PI * 2.0 * t_s / T + wobble_phase_[1]), 0.0);
  if (s.mode == SweepMode::kVehicleLoop) {
    // Drive counter-clockwise on a circle whose centre is loop_radius to the left of the start.
    const double yaw0 = s.start_yaw_deg * kDeg;
    const double psi = yaw0 + s.loop_speed_m_s * t_s / s.loop_radius_m;
    const Vec3 centre = s.start_position_m + s.loop_radius_m * Vec3(-std::sin(yaw0), std::cos(yaw0), 0);
    const Vec3 p = centre + s.loop_radius_m * Vec3(std::sin(psi), -std::cos(psi), 0.0);
    return makeSE3(rotationFromRpy(Vec3(smooth_wobble.x(), smooth_wobble.y(), psi)), p);
  }
  double yaw = 0.0;
  Vec3 wobble = smooth_wobble;
  if (s.mode == SweepMode::kStopAndGo) {
    const int k = std::clamp(static_cast<int>(std::floor(t_s / s.stop_interval_s)), 0,
                             std::max(stopCount() - 1, 0));
    yaw = stopYawDeg(k) * kDeg;
    wobble = stop_wobble_rpy_.empty() ? Vec3::Zero() : stop_wobble_rpy_[static_cast<std::size_t>(k)];
    const double into_move = t_s - stopTime(k) - stillDuration(k);
    if (s.record_between_stops && k + 1 < stopCount() && into_move > 0.0) {
      // Moving to stop k + 1: the share of the way done follows (1 - cos(pi u)) / 2, u in [0, 1],
      // so the speed starts and ends at zero.
      const double u = std::min(into_move / s.move_s, 1.0);
      const double w = 0.5 * (1.0 - std::cos(M_PI * u));
      yaw += w * (stopYawDeg(k + 1) - stopYawDeg(k)) * kDeg;
      if (!stop_wobble_rpy_.empty()) wobble += w * (stop_wobble_rpy_[static_cast<std::size_t>(k + 1)] - wobble);
    }
  } else {
    yaw = s.rate_deg_s * kDeg * t_s;
  }
  // Turntable: rotate (yaw about the vertical axis, then the platform's roll/pitch) about the
  // pivot where the axis meets the floor.
  Vec3 pivot = T_S_B0 * Vec3(s.axis_offset_m.x(), s.axis_offset_m.y(), 0.0);
  pivot.z() = 0.0;
  const SE3 to_pivot = makeSE3(Mat3::Identity(), pivot);
  const SE3 turn = makeSE3(rotationFromRpy(Vec3(wobble.x(), wobble.y(), yaw)), Vec3::Zero());
  return to_pivot * turn * to_pivot.inverse() * T_S_B0;
}

std::string sweepModeName(SweepMode mode) {
  switch (mode) {
    case SweepMode::kStopAndGo: return "stop-and-go";
    case SweepMode::kContinuous: return "continuous";
    case SweepMode::kVehicleLoop: return "vehicle-loop";
  }
  return "unknown";
}

bool parseSweepMode(const std::string& name, SweepMode* mode) {
  for (SweepMode m : {SweepMode::kStopAndGo, SweepMode::kContinuous, SweepMode::kVehicleLoop}) {
    if (sweepModeName(m) == name) {
      *mode = m;
      return true;
    }
  }
  return false;
}

}  // namespace rigcal::sim

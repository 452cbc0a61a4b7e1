// Sweeps: how the rig moves while the lidars record, as the base pose T_S_B(t) in the scene
// frame S, and when each lidar scans.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rigcal/core/se3.h"

namespace rigcal::sim {

enum class SweepMode {
  kStopAndGo,    ///< turntable: N stops, the rig still while it scans
  kContinuous,   ///< turntable turning at a constant rate: motion-distorted scans
  kVehicleLoop,  ///< the rig drives a tight circle (continuous, motion-distorted)
};

struct SweepSettings {
  SweepMode mode = SweepMode::kStopAndGo;
  int stops = 24;                  ///< stop-and-go: number of stops (ignored when stop_angles_deg is set)
  /// Stop-and-go: explicit turntable yaw of every stop, relative to the first [deg]. Empty: `stops`
  /// uniform stops k * sweep_angle_deg / stops. Non-empty: one stop per entry (any spacing, e.g. a
  /// gap; stopAnglesWithGap builds one), `stops` and `sweep_angle_deg` are not used for the stops.
  std::vector<double> stop_angles_deg;
  double sweep_angle_deg = 360.0;  ///< total turn (turntable) or arc of the loop [deg]
  double stop_interval_s = 1.0;    ///< stop-and-go: time from one stop to the next [s]
  /// Stop-and-go: the lidars keep scanning while the turntable moves from one stop to the next, as
  /// one continuous recording (scans every scan_period_s, per-point time on every scan, the moving
  /// ones motion-distorted). false: one scan per lidar at each stop, the turntable jumping between.
  bool record_between_stops = false;
  /// Stop-and-go with record_between_stops: the turntable moves to the next stop during the last
  /// move_s of each stop interval (cosine speed profile: still, smooth start and stop), so the rig
  /// is still for stop_interval_s - move_s at every stop (the last stop to the end) [s].
  double move_s = 0.4;
  double rate_deg_s = 20.0;        ///< continuous: turntable yaw rate [deg/s]
  /// Turntable axis position in the base frame at the first stop [m] (only x, y are used; the
  /// axis is vertical in the scene and the turntable surface is the floor, z = 0).
  Vec3 axis_offset_m = Vec3(-0.9, 0.35, 0.0);
  double wobble_deg = 0.0;         ///< roll/pitch wobble amplitude of the platform [deg]
  double loop_radius_m = 4.0;      ///< vehicle loop: radius of the circle [m]
  double loop_speed_m_s = 2.0;     ///< vehicle loop: speed [m/s]
  Vec3 start_position_m = Vec3(1.0, -0.5, 1.9);  ///< base lidar position in the scene at start [m]
  double start_yaw_deg = 10.0;     ///< base lidar heading in the scene at start [deg]
  int keyframe_every = 10;         ///< continuous / loop: every n-th base scan is a keyframe
  std::int64_t start_stamp_ns = 1000000000000000000;  ///< clock stamp of the sweep start [ns]
  /// True when the fields the mode uses are in range (stop-and-go: stops >= 1 or finite stop angles,
  /// move_s in (0, stop_interval_s) when recording between stops; continuous: rate_deg_s > 0; loop:
  /// radius and speed > 0; every mode: sweep_angle_deg > 0, keyframe_every >= 1); else false with
  /// the field and the value in *why.
  bool isValid(std::string* why = nullptr) const;
};

/// The motion of the base lidar; evaluated at any time in the sweep.
class Trajectory {
 public:
  Trajectory() = default;
  Trajectory(const SweepSettings& settings, std::uint64_t seed);

  /// T_S_B(t): base lidar pose in the scene frame at time t [s] since the sweep start.
  SE3 T_S_B(double t_s) const;
  /// Duration of the sweep [s].
  double duration() const;
  /// Stop-and-go: time of stop k since the sweep start [s].
  double stopTime(int k) const { return k * settings_.stop_interval_s; }
  /// Stop-and-go: number of stops (stop_angles_deg.size() when given, else stops).
  int stopCount() const;
  /// Stop-and-go: turntable yaw of stop k relative to the first stop [deg].
  double stopYawDeg(int k) const;
  /// Stop-and-go: the time after stopTime(k) at which the turntable starts moving to stop k + 1
  /// (record_between_stops: stop_interval_s - move_s; the last stop and the jumping mode: the whole
  /// interval) [s]; the rig is still on [stopTime(k), stopTime(k) + stillDuration(k)].
  double stillDuration(int k) const;
  /// The clock stamp of time t since the sweep start [ns], and back.
  std::int64_t stampNs(double t_s) const;
  double timeOf(std::int64_t stamp_ns) const;
  const SweepSettings& settings() const { return settings_; }

 private:
  SweepSettings settings_;
  std::vector<Vec3> stop_wobble_rpy_;  // stop-and-go: roll, pitch (, 0) per stop [rad]
  double wobble_phase_[2] = {0.0, 0.0};
};

/// Stop angles of `stops` stops `step_deg` apart, except that the step from stop gap_after to
/// stop gap_after + 1 is gap_deg: {0, s, .., a s, a s + g, a s + g + s, ..} [deg]. Empty when
/// stops < 2, step_deg <= 0, gap_deg <= 0 or gap_after is not in [0, stops - 2].
std::vector<double> stopAnglesWithGap(int stops, double step_deg, double gap_deg, int gap_after);

std::string sweepModeName(SweepMode mode);
/// Parses stop-and-go | continuous | vehicle-loop.
bool parseSweepMode(const std::string& name, SweepMode* mode);

}  // namespace rigcal::sim

// The simulated stop-and-go recording of the stop-detection tests: car-roof-4 (top and left) in
// the room, recorded between the stops too (sim `record_between_stops`), 1 s per stop, 0.4 s moves.
#pragma once

#include <string>

#include "rigcal/core/capture.h"
#include "rigcal/sim/simulator.h"

namespace rigcal::test {

inline sim::SimulationSettings recordedSweep(int stops, double step_deg) {
  sim::SimulationSettings s;
  std::string why;
  s.rig = sim::selectLidars(sim::builtinRig("car-roof-4"), "", {"right", "rear"}, &why);
  s.scene.kind = sim::SceneKind::kRoom;
  s.sweep.mode = sim::SweepMode::kStopAndGo;
  s.sweep.record_between_stops = true;
  s.sweep.stops = stops;
  s.sweep.sweep_angle_deg = stops * step_deg;
  s.sweep.stop_interval_s = 1.0;
  s.sweep.move_s = 0.4;
  s.sweep.wobble_deg = 1.0;
  s.seed = 11;
  s.num_threads = 2;
  return s;
}

/// The simulated recording as a capture read whole (every scan of every lidar, with the reader's
/// counts), with the true base poses when with_poses.
inline Capture captureOf(sim::SimulationResult sim, bool with_poses) {
  Capture c;
  for (auto& l : sim.lidars) {
    LidarRecording r;
    r.name = l.name;
    r.scans = std::move(l.scans);
    r.source = "sim/" + l.name;
    for (const Scan& s : r.scans) r.points += static_cast<std::int64_t>(s.size());
    r.files = static_cast<int>(r.scans.size());
    c.lidars.push_back(std::move(r));
  }
  if (with_poses) c.base_poses = sim.poses;
  c.source = "sim";
  return c;
}

}  // namespace rigcal::test

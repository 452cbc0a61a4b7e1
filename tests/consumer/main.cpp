// Calibrates a small simulated capture built in memory through the installed rigcal libraries.
// Exit 0 when the calibration recovers the simulator's extrinsics within 0.1 deg / 5 mm.
#include <cmath>
#include <cstdio>

#include "rigcal/pipeline/calibrate.h"
#include "rigcal/sim/rig.h"
#include "rigcal/sim/simulator.h"

int main() {
  using namespace rigcal;
  sim::SimulationSettings s;
  s.rig = sim::builtinRig("car-roof-4");
  s.sweep.stops = 12;
  s.num_threads = 2;
  const sim::SimulationResult sim = sim::simulate(s);
  if (!sim.ok) {
    std::printf("simulate: %s\n", sim.message.c_str());
    return 1;
  }
  Capture capture;
  capture.base_poses = sim.poses;  // the turntable's poses, as poses.txt would give them
  for (const sim::SimulatedLidar& l : sim.lidars) {
    LidarRecording rec;
    rec.name = l.name;
    rec.scans = l.scans;
    rec.initial_extrinsic = capture.lidars.empty() ? SE3::Identity()
                                                   : sim::perturbExtrinsic(l.T_B_L, 2.0, 0.05, 7);
    rec.noise = LidarNoiseSettings{l.range_sigma_m, l.angle_sigma_deg};
    capture.lidars.push_back(std::move(rec));
  }
  CalibrateSettings settings;
  settings.num_threads = 2;
  const CalibrationResult r = calibrate(std::move(capture), settings).result;
  int bad = 0;
  for (std::size_t k = 1; k < r.lidars.size(); ++k) {
    const SE3& truth = sim.lidars[k].T_B_L;
    const double deg = rotationDistance(r.lidars[k].T_base_lidar, truth) * 180.0 / M_PI;
    const double m = translationDistance(r.lidars[k].T_base_lidar, truth);
    std::printf("%s: %.4f deg, %.2f mm\n", r.lidars[k].name.c_str(), deg, m * 1e3);
    bad += !(deg < 0.1 && m < 0.005);
  }
  std::printf("status %s, %d lidars outside 0.1 deg / 5 mm\n", toString(r.status), bad);
  return bad == 0 ? 0 : 1;
}

// The rig simulator's in-process API: scene + rig + sweep + noise + seed in, exactly what a
// capture produces out (per-lidar scans with per-point time and plane_id labels) plus the truth.
// No file I/O here (lib/io writes the sweep directory and ground_truth.yaml).
//
// Frames: S scene, W = the base lidar frame at the first keyframe (so poses[0] / the first
// keyframe pose is identity), B base lidar, L any lidar. p_W = T_W_B(t) * T_B_L * p_L.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "rigcal/core/pose_track.h"
#include "rigcal/core/scan.h"
#include "rigcal/core/se3.h"
#include "rigcal/sim/error_model.h"
#include "rigcal/sim/lidar_model.h"
#include "rigcal/sim/rig.h"
#include "rigcal/sim/scene.h"
#include "rigcal/sim/sweep.h"

namespace rigcal::sim {

struct NoiseSettings {
  double scale = 1.0;    ///< multiplies every lidar's range and angle sigma (0 = noise-free) [-]
  bool dropout = true;   ///< apply each lidar's dropout probability
  /// True when scale >= 0 (and finite); else false with the field and the value in *why.
  bool isValid(std::string* why = nullptr) const;
};

struct SimulationSettings {
  SceneSettings scene;
  Rig rig;                     ///< e.g. builtinRig("car-roof-4") or sim::loadRigFile(...)
  SweepSettings sweep;
  NoiseSettings noise;
  ErrorSettings errors;        ///< error sources beyond the point noise (all off by default)
  std::uint64_t seed = 1;      ///< every random draw derives from it (same seed, same output)
  int num_threads = 1;         ///< scans simulated in parallel; output does not depend on it
  /// True when the rig and every nested struct are valid and, stop-and-go, stop_interval_s exceeds
  /// every lidar's clock offset + scan period; else false with the field path ("sweep.stops must be
  /// >= 1 (is 0)") or the rig's problem in *why. simulate() refuses invalid settings with it.
  bool isValid(std::string* why = nullptr) const;
};

/// One lidar of the result. Its scans are in time order; in stop-and-go scans[j] is keyframe j.
struct SimulatedLidar {
  std::string name;
  LidarModel model;             ///< including the noise the points were drawn with (unscaled)
  double range_sigma_m = 0.0;   ///< noise actually applied (model noise * NoiseSettings::scale)
  double angle_sigma_deg = 0.0;
  SE3 T_B_L = SE3::Identity();  ///< true extrinsic
  double clock_offset_s = 0.0;
  LidarErrors errors;           ///< the intrinsic errors drawn for this capture (zero when off)
  std::vector<Scan> scans;      ///< points in L at each point's time; label = plane id
};

struct SimulationResult {
  bool ok = false;
  std::string message;          ///< why not ok
  std::string scene_name;
  std::string base_lidar;
  std::vector<SimulatedLidar> lidars;          ///< base lidar first, then the rig's order
  std::vector<StampedPose> poses;              ///< T_W_B at every scan stamp, sorted, unique
  std::vector<std::int64_t> keyframe_stamps_ns;///< base-lidar scan stamps of the keyframes
  /// Stop-and-go with record_between_stops: the still window [first, last] of every stop [ns]
  /// (keyframe_stamps_ns has the middle base scan wholly inside each); empty otherwise.
  std::vector<std::pair<std::int64_t, std::int64_t>> stop_windows_ns;
  std::vector<ScenePlane> planes;              ///< every scene face as a plane in W, by id
  std::vector<Face> faces;                     ///< the scene faces in W (same ids)
  SE3 T_S_W = SE3::Identity();                 ///< W in the scene frame
  Trajectory trajectory;                       ///< T_S_B(t) for any time

  /// T_W_B at any clock stamp in the sweep (exact, from the trajectory) [ns].
  SE3 T_W_B(std::int64_t stamp_ns) const;
  /// The lidar with this name, nullptr if none.
  const SimulatedLidar* lidar(const std::string& name) const;
  /// The plane with this id, nullptr if none.
  const ScenePlane* plane(int id) const;
};

/// Runs the simulation. Never throws on bad settings: ok = false with a message.
SimulationResult simulate(const SimulationSettings& settings);

/// The truth perturbed by exactly rotation_deg and translation_m in random directions drawn from
/// seed: R = Exp(rotation_deg * u) R_true, t = t_true + translation_m * w (|u| = |w| = 1).
SE3 perturbExtrinsic(const SE3& T_true, double rotation_deg, double translation_m,
                     std::uint64_t seed);

}  // namespace rigcal::sim

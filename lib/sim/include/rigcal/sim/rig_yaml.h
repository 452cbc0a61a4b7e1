// YAML of the simulator: rigs (configs/rigs/*.yaml) in, ground_truth.yaml and the ready-to-run
// calibration config out. yaml-cpp stays inside rig_yaml.cpp.
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "rigcal/sim/rig.h"
#include "rigcal/sim/simulator.h"

namespace rigcal::sim {

struct RigFileResult {
  bool ok = false;
  std::string error;  ///< "<file>:<line>: <key>: expected ..., found ..." when not ok
  Rig rig;
};

/// Loads a rig file (format in docs/simulator.md). Missing keys take the LidarModel defaults;
/// unknown keys and wrong types are errors naming the key and line.
RigFileResult loadRigFile(const std::string& path);

/// What ground_truth.yaml records besides the simulation result itself.
struct GroundTruthInfo {
  std::string rig_name;
  std::string sweep_mode;
  std::uint64_t seed = 0;
  std::string command;  ///< the command that regenerates the output
};

/// Writes ground_truth.yaml: base_lidar, lidars.<name>.{T_base_lidar, translation_m,
/// quaternion_xyzw, rpy_deg, clock_offset_s, noise}, poses [{stamp_ns, T_world_base}],
/// keyframes [stamp_ns], planes, scene, rig, seed, command. False with *error on failure.
bool writeGroundTruth(const std::string& path, const SimulationResult& result,
                      const GroundTruthInfo& info, std::string* error);

/// Initial extrinsic per non-base lidar for the calibration config.
struct InitialExtrinsic {
  bool automatic = false;       ///< write `initial_extrinsic: auto`
  SE3 T_B_L = SE3::Identity();  ///< otherwise this guess
};

/// Writes the calibration config: data (relative to the config), base_lidar, lidars.<name>.
/// {initial_extrinsic, noise}, capture {mode: sweep}. False with *error on failure.
bool writeCalibrationConfig(const std::string& path, const std::string& data_dir,
                            const SimulationResult& result,
                            const std::map<std::string, InitialExtrinsic>& initial,
                            std::string* error);

/// The true extrinsics of a ground_truth.yaml (lidars.<name>.T_base_lidar), for scoring any
/// output against the simulator's truth. Throws rigcal::Error (kData) naming the file and key.
std::map<std::string, SE3> readGroundTruthExtrinsics(const std::string& path);

}  // namespace rigcal::sim

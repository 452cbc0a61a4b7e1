// A rig: named lidars with their models and true extrinsics T_B_L (B = the base lidar's frame).
#pragma once

#include <string>
#include <vector>

#include "rigcal/core/se3.h"
#include "rigcal/sim/lidar_model.h"

namespace rigcal::sim {

struct RigLidar {
  std::string name;
  LidarModel model;
  SE3 T_B_L = SE3::Identity();  ///< true extrinsic: maps points of this lidar into the base frame
  /// Scan start offset against the base lidar on the common clock [s], in [0, scan period):
  /// the lidars are not synchronised, their scans start at t_base + clock_offset_s and are
  /// stamped with that true time.
  double clock_offset_s = 0.0;
};

struct Rig {
  std::string name;
  std::string base_lidar;           ///< name of the base lidar; its T_B_L is identity
  std::vector<RigLidar> lidars;

  /// Index of the lidar with this name, -1 if none.
  int index(const std::string& lidar_name) const;
  /// True if the rig is usable; else false with what is wrong (no lidars, unknown base, base not
  /// identity...) in *why.
  bool isValid(std::string* why = nullptr) const;
};

/// The same rig with the lidars named in `exclude` left out and `base_lidar` as its base (empty:
/// keep the base). Extrinsics are re-expressed in the new base frame, T_B'_L = T_B_B'^-1 T_B_L,
/// and clock offsets made relative to the new base's (wrapped into [0, scan period)). Empty rig
/// (no lidars) with the reason in *error for an unknown name or an excluded base.
Rig selectLidars(const Rig& rig, const std::string& base_lidar, const std::vector<std::string>& exclude,
                 std::string* error = nullptr);

/// Rigs built into the simulator: "car-roof-4" and "mid100-avia" (the same as
/// configs/rigs/<name>.yaml, which a test checks). Empty rig (no lidars) for an unknown name.
Rig builtinRig(const std::string& name);

}  // namespace rigcal::sim

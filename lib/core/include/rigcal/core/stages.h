// Staged optimisation of the rig (DESIGN.md "Stages"): (1) base poses from base-lidar clusters,
// (2) extrinsics with poses fixed, (3) joint; each callable alone, and a schedule of rounds that
// re-associates with the current state before every stage, coarse to fine.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "rigcal/core/observations.h"
#include "rigcal/core/rig.h"
#include "rigcal/core/solver.h"

namespace rigcal {

enum class Stage { kPosesOnly, kExtrinsicsOnly, kJoint };
const char* toString(Stage stage);

struct StageSettings {
  LmSettings lm;                     ///< solver settings of every stage
  RobustSettings robust;             ///< feature weights
  std::vector<double> noise_sigma_m; ///< per lidar [m]
  int num_threads = 1;
  int gauge_keyframe = 0;
  /// Keyframes whose poses may move (empty: all). Extrinsics fixed by the caller (poses known from
  /// elsewhere) or free.
  std::vector<char> pose_free;
  std::vector<char> extrinsic_free;  ///< empty: all but the base
  /// Stage 1 moves only the poses basePinnedKeyframes accepts at these marginal limits.
  double pose_stage_max_stddev_rad = 0.1 * M_PI / 180.0;  ///< [rad]
  double pose_stage_max_stddev_m = 0.01;                   ///< [m]
  /// True when every field is in range (lm, robust, sigmas > 0, threads >= 1); else false with
  /// the field and the value in *why.
  bool isValid(std::string* why = nullptr) const;
};

struct ScheduleSettings {
  int rounds = 3;  ///< association rounds; round r uses the association schedule's round r
  std::vector<Stage> stages = {Stage::kPosesOnly, Stage::kExtrinsicsOnly, Stage::kJoint};
  StageSettings stage;
  /// True when rounds >= 1, there is at least one stage and `stage` is valid; else false with the
  /// field and the value in *why.
  bool isValid(std::string* why = nullptr) const;
};

struct StageRun {
  int round = 0;
  Stage stage = Stage::kJoint;
  LmResult lm;
  int features = 0;           ///< features the stage saw
  int free_poses = 0;         ///< poses it moved
  double seconds = 0.0;       ///< association + solve
};

struct ScheduleResult {
  RigState state;
  std::vector<StageRun> runs;
  bool converged = false;     ///< the last joint (or last) stage converged
};

/// The rig-problem settings every stage shares: robust weights, noise sigmas, threads and gauge of
/// `stage` (pose_free, extrinsic_free and use_lidar left empty: the stage or the caller sets them).
RigProblemSettings rigProblemSettings(const StageSettings& stage);

/// Associates features at a state for round r (the voxel association, or ground truth in tests).
using AssociateFn = std::function<Features(const RigState& state, int round)>;

/// Keyframes connected to the gauge keyframe through features the base lidar (index 0) sees in
/// two or more keyframes. Stage 1 may move only these; a small-FoV base with gaps between stops
/// leaves the others to the joint stage, where every lidar's clusters connect them.
std::vector<char> baseConnectedKeyframes(const Features& features, int num_keyframes, int gauge_keyframe);

/// Keyframes whose pose the base lidar's own features pin in all six directions, relative to the
/// gauge and jointly with every other free pose: the marginal covariance of the pose in the
/// base-only Laplace information of all free poses (keyframeConnectivity, connectivity.h) has a
/// 1-sigma within max_stddev_rad / max_stddev_m in every direction. A narrow base (a 38 deg cone
/// that sees a wall, the floor and the ceiling) leaves a keyframe free to slide along the wall, and
/// a group of keyframes tied to the rest by a few base features across a gap between stops (a
/// floor plane) is pinned inside itself but free to slide as a whole: the conditional test (each
/// pose with the others held) passes every pose of such a group, the marginal one none. Stage 1
/// would move them there, and the joint stage, re-associating at the displaced state, could not
/// bring them back. `problem_settings`: base only; its pose_free says which poses are tested.
std::vector<char> basePinnedKeyframes(const Features& features, int num_keyframes, int num_lidars,
                                      RigProblemSettings problem_settings, const RigState& state,
                                      double max_stddev_rad, double max_stddev_m);

/// Runs one stage on the given features from `state` (updated in place).
StageRun runStage(Stage stage, const Features& features, int num_keyframes, int num_lidars,
                  const StageSettings& settings, RigState* state);

/// Rounds x stages with re-association before every stage.
ScheduleResult runSchedule(const RigState& initial, int num_keyframes, int num_lidars,
                           const AssociateFn& associate, const ScheduleSettings& settings);

}  // namespace rigcal

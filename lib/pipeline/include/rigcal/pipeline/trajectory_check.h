// The final re-check of the trajectory (docs/algorithms.md "Trajectory check"): at the solution,
// with the finest association and every lidar, is every keyframe pose held to the rest by the
// features observed by scans of it and of other keyframes? A group that only the pose stage (base
// lidar alone) or nothing at all tied to the rest can sit beside the true trajectory as a whole
// with every residual small; the result must not then read `ok`.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rigcal/core/connectivity.h"
#include "rigcal/core/rig.h"

namespace rigcal {

struct TrajectoryCheck {
  KeyframeConnectivity connectivity;
  bool ok = true;
  std::vector<std::string> warnings;  ///< one per loose group, naming its keyframes by stamp
  double worst_stddev_rotation_deg = 0.0;  ///< largest marginal pose 1-sigma over keyframes [deg]
  double worst_stddev_translation_m = 0.0; ///< [m]
};

/// Runs keyframeConnectivity on the problem (every lidar, the poses and extrinsics the schedule
/// freed; robust weights updated at the state by the caller) and words the loose groups.
TrajectoryCheck checkTrajectory(const RigProblem& problem, const RigState& state,
                                const std::vector<std::int64_t>& keyframe_stamps_ns,
                                const ConnectivitySettings& settings);

}  // namespace rigcal

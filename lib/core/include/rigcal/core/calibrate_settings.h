// Everything `calibrate` can be told besides the capture: plain settings structs with in-class
// defaults (the one place a default lives). io fills them from the config's sections
// (docs/config.md); a set-up script may fill them directly.
#pragma once

#include <functional>
#include <map>
#include <string>

#include "rigcal/core/connectivity.h"
#include "rigcal/core/covariance.h"
#include "rigcal/core/covariance_terms.h"
#include "rigcal/core/settings/initial_guess_settings.h"
#include "rigcal/core/settings/keyframe_settings.h"
#include "rigcal/core/settings/map_quality_settings.h"
#include "rigcal/core/stages.h"
#include "rigcal/core/voxel/voxel_settings.h"

namespace rigcal {

/// Progress messages for the command line (the libraries themselves never print).
using LogFn = std::function<void(const std::string&)>;
/// Cancellation check (true: stop); empty never cancels.
using CancelFn = std::function<bool()>;

struct CalibrateSettings {
  KeyframeSettings keyframes;          ///< keyframe selection on the base lidar
  RigOdometrySettings trajectory;      ///< initial base trajectory when no poses are given
  ScheduleSettings schedule;           ///< rounds x stages, LM settings
  VoxelSettings association;           ///< voxel association (noise models filled per lidar)
  CovarianceSettings covariance;       ///< observability limits
  UncertaintySettings uncertainty;     ///< the covariance terms measured on the capture
  /// Final trajectory check: a keyframe pose whose marginal 1-sigma at the solution exceeds these
  /// limits makes the result `degenerate` (pipeline/trajectory_check.h).
  ConnectivitySettings trajectory_check;
  MapQualitySettings map_quality;      ///< the `map` section of the results
  /// Extrinsics of a reference calibration by lidar name (`rigcal calibrate --reference FILE`),
  /// whose map quality is computed on the result's poses beside the result's; empty: none. Every
  /// lidar but the base must be present. reference_source names where they came from.
  std::map<std::string, SE3> reference_extrinsics;
  std::string reference_source;
  InitialGuessSettings initial_guess;  ///< automatic initial extrinsics (`auto`, static captures)
  int num_threads = 1;                 ///< worker threads [threads]
  /// Cancellation (SIGINT in the app): polled between steps, at every stage boundary and before
  /// every LM iteration; true aborts with rigcal::Error of kind kInterrupted. Empty: never.
  CancelFn cancelled;
  /// True when every nested settings struct is valid and num_threads >= 1; else false with the
  /// path of the field and its value in *why (e.g. "schedule.stage.lm.max_iterations must be >= 1").
  bool isValid(std::string* why = nullptr) const;
};

}  // namespace rigcal

// Everything `calibrate` can be told besides the capture: plain settings structs with in-class
// defaults (the one place a default lives). io fills them from the config's sections
// (docs/config.md); a set-up script may fill them directly.
#pragma once

#include <functional>
#include <string>

#include "rigcal/core/covariance.h"
#include "rigcal/core/settings/initial_guess_settings.h"
#include "rigcal/core/settings/keyframe_settings.h"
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

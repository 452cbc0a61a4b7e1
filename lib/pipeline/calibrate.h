// `rigcal calibrate`: ingest -> initial guess -> association -> staged joint BA -> covariance ->
// result, and the files of OUT written all at once (never a partial or mixed OUT).
#pragma once

#include <string>
#include <vector>

#include "core/calibration_result.h"
#include "core/covariance.h"
#include "core/covariance_terms.h"
#include "core/stages.h"
#include "core/voxel/voxel_settings.h"
#include "io/config.h"
#include "io/merged_cloud.h"
#include "pipeline/capture.h"
#include "pipeline/initial_guess.h"

namespace rigcal {

struct CalibrateSettings {
  ScheduleSettings schedule;           ///< rounds x stages, LM settings
  VoxelSettings association;           ///< voxel association (noise models filled from the config)
  CovarianceSettings covariance;       ///< observability limits
  UncertaintySettings uncertainty;     ///< the measured covariance terms (config uncertainty.*)
  InitialGuessSettings initial_guess;  ///< automatic initial extrinsics (`auto`, static captures)
  int num_threads = 1;
  /// Cancellation (SIGINT in the app): polled between scan files, at every stage boundary and
  /// before every LM iteration; true aborts with rigcal::Error of kind kInterrupted. Empty: never.
  CancelFn cancelled;
};

struct CalibrationRun {
  CalibrationResult result;
  Capture capture;
  io::MergedClouds before, after;
};

/// Runs the calibration on a loaded config. Throws rigcal::Error for config and input-data errors;
/// an untrustworthy result (degenerate, not converged) is returned with that status.
CalibrationRun calibrate(const Config& config, const CalibrateSettings& settings, const LogFn& log = {});

/// Writes every output file into a fresh temporary directory beside out_dir, then replaces out_dir
/// with it in one rename; an earlier OUT is untouched when anything fails. Returns the final paths.
/// `cancelled` is polled once the files are written, before the rename: true removes the temporary
/// directory and throws kInterrupted (OUT untouched). On any exception the temporary directory goes.
std::vector<std::string> writeOutputs(const CalibrationRun& run, const std::string& out_dir,
                                      const CancelFn& cancelled = {});

/// `rigcal report OUT`: rebuilds OUT/report.txt and report.html from OUT/results.yaml and the
/// capture (the config recorded in the results, or config_path when given). Returns the paths.
std::vector<std::string> rebuildReport(const std::string& out_dir, const std::string& config_path = "",
                                       const LogFn& log = {});

/// Merged map of every used scan at a state (for the report and merged_*.pcd).
io::MergedClouds mergeClouds(const Capture& capture, const std::vector<SE3>& T_W_B,
                             const std::vector<SE3>& T_B_L, std::size_t max_points = 2'000'000);

}  // namespace rigcal

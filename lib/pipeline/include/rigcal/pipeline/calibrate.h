// `calibrate`: capture -> keyframes -> initial guess -> association -> staged joint BA ->
// covariance -> result, in memory (io::loadCapture reads a capture, io::writeOutputFolder writes
// the result).
#pragma once

#include <string>
#include <vector>

#include "rigcal/core/calibration_result.h"
#include "rigcal/core/covariance.h"
#include "rigcal/core/stages.h"
#include "rigcal/core/voxel/voxel_settings.h"
#include "rigcal/core/calibrate_settings.h"
#include "rigcal/core/capture.h"
#include "rigcal/core/merged_cloud.h"
#include "rigcal/pipeline/capture.h"
#include "rigcal/pipeline/initial_guess.h"

namespace rigcal {

struct CalibrationRun {
  CalibrationResult result;
  KeyframedCapture capture;
  MergedClouds before, after;
};

/// Calibrates a capture (its scans move into run.capture). Throws rigcal::Error for input-data
/// errors (kData), Ctrl-C (kInterrupted) and settings that fail CalibrateSettings::isValid (kUsage,
/// "invalid settings: <field> must be ...", before any work); an untrustworthy result (degenerate,
/// not converged) is returned with that status.
CalibrationRun calibrate(Capture capture, const CalibrateSettings& settings, const LogFn& log = {});

/// Merged map of every used scan at a state (for the report and merged_*.pcd).
MergedClouds mergeClouds(const KeyframedCapture& capture, const std::vector<SE3>& T_W_B,
                             const std::vector<SE3>& T_B_L, std::size_t max_points = 2'000'000);

}  // namespace rigcal

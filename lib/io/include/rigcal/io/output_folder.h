// OUT, the output folder of `rigcal calibrate` (docs/usage.md "OUT"): decided before any work,
// written whole or not at all, and never in place of something rigcal did not write.
#pragma once

#include <string>
#include <vector>

#include "rigcal/core/calibrate_settings.h"
#include "rigcal/core/calibration_result.h"
#include "rigcal/core/merged_cloud.h"

namespace rigcal::io {

/// Throws rigcal::Error (kUsage) naming the path unless OUT may be (re)placed: OUT may be absent,
/// an empty folder, or a previous rigcal output folder (it holds results.yaml); anything else (a
/// folder with other files, a regular file) only with `force`. Never: OUT equal to or containing
/// one of `inputs` (the data, the config), or the current folder. Call it before reading data.
void checkOutputFolder(const std::string& out_dir, const std::vector<std::string>& inputs, bool force);

/// Writes every output file (outputs.h) into a fresh temporary folder beside out_dir, then
/// replaces out_dir with it in one rename; an earlier OUT is untouched when anything fails.
/// Returns the final paths. `cancelled` is polled once the files are written, before the rename:
/// true removes the temporary folder and throws kInterrupted (OUT untouched).
std::vector<std::string> writeOutputFolder(const CalibrationResult& result, const MergedClouds& before,
                                           const MergedClouds& after, const std::string& out_dir,
                                           const CancelFn& cancelled = {});

/// Rewrites OUT/report.txt and report.html (each file replaced whole). Returns the paths.
std::vector<std::string> rewriteReport(const CalibrationResult& result, const MergedClouds& before,
                                       const MergedClouds& after, const std::string& out_dir);

}  // namespace rigcal::io

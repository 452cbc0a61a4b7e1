// Every file of OUT in one call (DESIGN.md "Files", docs/output-format.md): results.yaml,
// results.json, poses.txt, the integration snippets, merged_before.pcd / merged_after.pcd and
// report.txt / report.html. The caller (rigcal calibrate) writes into a temporary directory and
// renames it, so OUT is never partial.
#pragma once

#include <string>
#include <vector>

#include "rigcal/core/calibration_result.h"
#include "rigcal/io/integration_io.h"
#include "rigcal/io/merged_cloud.h"
#include "rigcal/io/report.h"

namespace rigcal::io {

struct OutputSettings {
  IntegrationSettings integration;
  ReportSettings report;
  bool write_merged_clouds = true;  ///< merged_before.pcd / merged_after.pcd (skipped when empty)
  /// True when integration and report are valid; else false with the field path in *why.
  bool isValid(std::string* why = nullptr) const;
};

/// Writes every output file into the existing directory `out_dir`; returns the paths written in
/// order. Throws rigcal::Error (kUsage, "invalid settings: ...") before writing anything when the
/// settings are not valid, and (kData) on the first file that cannot be written.
std::vector<std::string> writeOutputs(const CalibrationResult& result, const MergedClouds& before,
                                      const MergedClouds& after, const std::string& out_dir,
                                      const OutputSettings& settings = {});

}  // namespace rigcal::io

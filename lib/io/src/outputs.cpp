#include "rigcal/io/outputs.h"

#include <filesystem>

#include "rigcal/core/error.h"
#include "rigcal/io/results_io.h"

namespace rigcal::io {

std::vector<std::string> writeOutputs(const CalibrationResult& result, const MergedClouds& before,
                                      const MergedClouds& after, const std::string& out_dir,
                                      const OutputSettings& settings) {
  if (std::string why; !settings.isValid(&why)) throw Error(ErrorKind::kUsage, "invalid settings: " + why);
  std::vector<std::string> written = writeResultFiles(result, out_dir);
  for (const std::string& p : writeIntegrationFiles(result, out_dir, settings.integration)) written.push_back(p);
  if (settings.write_merged_clouds) {
    for (const auto& [cloud, name] : {std::pair<const MergedClouds*, const char*>{&before, "merged_before.pcd"},
                                      {&after, "merged_after.pcd"}}) {
      if (cloud->size() == 0) continue;
      const std::string path = (std::filesystem::path(out_dir) / name).string();
      writeMergedPcd(path, *cloud);
      written.push_back(path);
    }
  }
  for (const std::string& p : writeReport(result, before, after, out_dir, settings.report)) written.push_back(p);
  return written;
}

}  // namespace rigcal::io

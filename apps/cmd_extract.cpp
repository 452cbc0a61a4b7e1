// rigcal extract: the sweep directory a config's recording (a ROS bag, or a sweep directory) gives
// the calibration - one PCD per lidar per keyframe and, when base poses were given, poses.txt - so
// a user can inspect and archive exactly what was used. Thin: io::loadCapture -> keyframeCapture
// -> writeSweepDirectory, written into a temporary folder and renamed into place.
#include <spdlog/spdlog.h>

#include <unistd.h>

#include <filesystem>
#include <memory>

#include "commands.h"
#include "read_capture.h"
#include "rigcal/core/error.h"
#include "rigcal/io/config.h"
#include "rigcal/io/load_capture.h"
#include "rigcal/io/output_folder.h"
#include "rigcal/io/sweep_dir.h"
#include "rigcal/pipeline/capture.h"

namespace rigcal::app {

namespace {

struct ExtractOptions {
  std::string config, out;
  bool force = false;
};

// The keyframed scans as a Capture again (what writeSweepDirectory writes): each lidar's scans at
// their own stamps, the base poses of the keyframes when the trajectory came from given poses.
Capture keyframedAsCapture(const KeyframedCapture& k) {
  Capture c;
  c.mode = k.mode;
  for (const KeyframedLidar& l : k.lidars) {
    LidarRecording r;
    r.name = l.name;
    r.scans = l.scans;
    c.lidars.push_back(std::move(r));
  }
  if (k.trajectory_source == "poses.txt")
    for (std::size_t j = 0; j < k.T_W_B.size(); ++j) c.base_poses.push_back({k.keyframe_stamps_ns[j], k.T_W_B[j]});
  return c;
}

int runExtract(const ExtractOptions& o) {
  spdlog::set_pattern("%v");
  namespace fs = std::filesystem;
  const Config config = loadConfig(o.config);
  io::checkOutputFolder(o.out, {config.data_dir, config.source_path}, o.force);
  const LogFn log = [](const std::string& m) { spdlog::info("  {}", m); };
  const CalibrateSettings settings = io::calibrateSettings(config);
  const KeyframedCapture keyframed = keyframeCapture(readCapture(config, settings, log), settings, log);
  const fs::path out = fs::absolute(o.out).lexically_normal();
  const fs::path tmp = out.parent_path() / (out.filename().string() + ".tmp-" + std::to_string(::getpid()));
  std::error_code ec;
  fs::remove_all(tmp, ec);
  std::vector<std::string> files;
  try {
    files = writeSweepDirectory(keyframedAsCapture(keyframed), tmp.string());
    fs::remove_all(out, ec);
    fs::rename(tmp, out);
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
  spdlog::info("extract: {} keyframes, {} files into {} (trajectory from {}{})", keyframed.keyframe_stamps_ns.size(),
               files.size(), out.string(), keyframed.trajectory_source,
               keyframed.trajectory_source == "poses.txt" ? ", written as poses.txt" : "; no poses.txt written");
  for (const auto& w : keyframed.warnings) spdlog::warn("warning: {}", w);
  return kOk;
}

}  // namespace

Command registerExtract(CLI::App& parent) {
  auto o = std::make_shared<ExtractOptions>();
  CLI::App* app = parent.add_subcommand(
      "extract",
      "Write the sweep directory the config's recording gives the calibration: OUT/<lidar>/<stamp_ns>.pcd\n"
      "for every lidar's scan at every keyframe, and OUT/poses.txt when base poses were given (config\n"
      "`poses`, or the sweep's poses.txt). Reads ROS bags (MCAP, rosbag2 SQLite, ROS 1) without ROS;\n"
      "point `data:` at OUT (without `topic:` keys) to calibrate from the extracted files.\n\n"
      "Exit codes: 0 ok, 1 usage or config error (OUT exists and is not empty without --force),\n"
      "            2 input data error (the bag or a scan).");
  app->add_option("--config", o->config, "calibration config YAML")->required()->check(CLI::ExistingFile);
  app->add_option("--out", o->out, "output folder (created; replaced only when empty or with --force)")->required();
  app->add_flag("--force", o->force, "replace OUT even when it holds other files");
  return Command{app, [o]() { return runExtract(*o); }};
}

}  // namespace rigcal::app

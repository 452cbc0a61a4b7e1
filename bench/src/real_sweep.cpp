// The pipeline suite's real sweep (rigcal/bench/suites.h): calibrate() end to end from the
// config's start and from `auto`, per-stage times and peak resident memory of each.
#include <malloc.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <utility>

#include "measure.h"
#include "rigcal/bench/suites.h"
#include "rigcal/core/error.h"
#include "rigcal/io/config.h"
#include "rigcal/io/load_capture.h"
#include "rigcal/pipeline/calibrate.h"

namespace rigcal::bench {

namespace fs = std::filesystem;

namespace {

RealSweepRun runOnce(const std::string& name, const Config& config, int num_threads) {
  RealSweepRun out;
  out.name = name;
  CalibrateSettings cs = io::calibrateSettings(config);
  cs.num_threads = std::max(1, num_threads);
  malloc_trim(0);  // hand freed heap back, so the peak is this run's own
  const bool peak_known = measure::resetPeakRss();
  CalibrationRun run;
  double read_s = 0.0;
  out.time = measure::timed([&] {
    const measure::Stopwatch read;
    Capture capture = io::loadCapture(config);
    read_s = read.elapsed().wall_s;
    run = calibrate(std::move(capture), cs);
  });
  if (peak_known) out.peak_rss_bytes = measure::procStatusBytes("VmHWM");
  out.stages.push_back({"read", read_s});
  for (const StageTiming& st : run.result.runtime) out.stages.push_back({st.name, st.seconds});
  out.status = toString(run.result.status);
  out.keyframes = static_cast<int>(run.result.keyframe_stamps_ns.size());
  for (const LidarResult& l : run.result.lidars) {
    if (l.name == config.base_lidar) continue;
    out.lidars.push_back(l.name);
    out.T_B_L.push_back(l.T_base_lidar);
  }
  return out;
}

}  // namespace

RealSweepResult runRealSweep(const std::string& dir, int num_threads) {
  RealSweepResult out;
  out.dir = dir;
  const Config config = loadConfig((fs::path(dir) / "config.yaml").string());
  Config automatic = config;
  for (LidarSettings& l : automatic.lidars)
    if (l.name != config.base_lidar) l.initial_extrinsic.reset();
  const auto least = [](RealSweepRun* kept, RealSweepRun run) {
    if (kept->name.empty() || run.time.cpu_s < kept->time.cpu_s) *kept = std::move(run);
  };
  out.repetitions = kRealSweepRepetitions;
  for (int r = 0; r < out.repetitions; ++r) {
    least(&out.from_config, runOnce("config start", config, num_threads));
    least(&out.from_auto, runOnce("auto", automatic, num_threads));
  }
  for (std::size_t k = 0; k < out.from_config.T_B_L.size() && k < out.from_auto.T_B_L.size(); ++k)
    out.auto_vs_config.push_back(poseError(out.from_auto.T_B_L[k], out.from_config.T_B_L[k]));
  out.cpu_ratio = out.from_auto.time.cpu_s / std::max(out.from_config.time.cpu_s, 1e-9);
  return out;
}

std::string findRealSweep() {
  std::vector<fs::path> candidates;
  if (const char* env = std::getenv("RIGCAL_REAL_SWEEP")) candidates.emplace_back(env);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) candidates.push_back(exe.parent_path() / ".." / ".." / ".." / "shared" / "data" / "mlcc-scene2");
  for (const fs::path& c : candidates)
    if (fs::exists(c / "config.yaml", ec)) return fs::absolute(c).lexically_normal().string();
  return "";
}

}  // namespace rigcal::bench

// `rigcal simulate`: runs lib/sim and writes the sweep directory, ground_truth.yaml and a
// ready-to-run calibration config (docs/simulator.md).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "rigcal/io/point_file_write.h"
#include "rigcal/sim/rig_yaml.h"
#include "rigcal/sim/random.h"
#include "rigcal/sim/simulator.h"

namespace rigcal::app {

namespace {
namespace fs = std::filesystem;

struct SimulateOptions {
  std::string rig;
  std::string scene = "room";
  std::string mode = "stop-and-go";
  std::string out;
  double init_error_deg = 0.0;
  double init_error_m = 0.0;
  bool init_auto = false;
  bool no_dropout = false;
  bool force = false;
  int threads = 2;
  std::vector<double> axis_offset;
  std::vector<double> stop_angles;   // --stop-angles-deg
  double gap_deg = 0.0;              // --gap-deg
  int gap_after = -1;                // --gap-after (-1: the middle stop)
  std::string base_lidar;            // --base-lidar
  std::vector<std::string> exclude;  // --exclude-lidar
  double stop_scan_s = 0.0;          // --stop-scan-s (0: each lidar's scan period)
  std::string errors = "none";       // --errors none | realistic
  std::map<std::string, std::string> error_source;  // --error-<source> on | off
  sim::SimulationSettings settings;
  std::string command;  // canonical command line (without --out, --threads, --force)
};

// The command as typed, less the options that do not change the output, so regenerating into
// another folder records the same command.
std::string canonicalCommand(int argc, char** argv) {
  std::string cmd = "rigcal";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" || a == "-o" || a == "--threads") {
      ++i;
      continue;
    }
    if (a.rfind("--out=", 0) == 0 || a.rfind("--threads=", 0) == 0 || a == "--force") continue;
    cmd += " " + a;
  }
  return cmd;
}

int run(SimulateOptions& o) {
  using Clock = std::chrono::steady_clock;
  const auto t_start = Clock::now();
  sim::SimulationSettings& s = o.settings;
  if (fs::is_regular_file(o.rig)) {
    sim::RigFileResult rig = sim::loadRigFile(o.rig);
    if (!rig.ok) {
      std::cerr << "rigcal simulate: " << rig.error << "\n";
      return kUsage;
    }
    s.rig = rig.rig;
  } else {
    s.rig = sim::builtinRig(o.rig);
    if (s.rig.lidars.empty()) {
      std::cerr << "rigcal simulate: --rig '" << o.rig
                << "' is neither a rig file nor a built-in rig (car-roof-4, mid100-avia)\n";
      return kUsage;
    }
  }
  if (!o.base_lidar.empty() || !o.exclude.empty()) {
    std::string why;
    s.rig = sim::selectLidars(s.rig, o.base_lidar, o.exclude, &why);
    if (s.rig.lidars.empty()) {
      std::cerr << "rigcal simulate: --base-lidar / --exclude-lidar: " << why << "\n";
      return kUsage;
    }
  }
  if (!o.stop_angles.empty() && o.gap_deg > 0.0) {
    std::cerr << "rigcal simulate: give --stop-angles-deg or --gap-deg, not both\n";
    return kUsage;
  }
  if (!o.stop_angles.empty()) s.sweep.stop_angles_deg = o.stop_angles;
  if (o.gap_deg > 0.0) {
    const int after = o.gap_after >= 0 ? o.gap_after : (s.sweep.stops - 1) / 2;
    s.sweep.stop_angles_deg =
        sim::stopAnglesWithGap(s.sweep.stops, s.sweep.sweep_angle_deg / std::max(s.sweep.stops, 1), o.gap_deg, after);
    if (s.sweep.stop_angles_deg.empty()) {
      std::cerr << "rigcal simulate: --gap-deg needs --stops >= 2 and --gap-after in [0, stops - 2]\n";
      return kUsage;
    }
  }
  if (!sim::parseSweepMode(o.mode, &s.sweep.mode)) {
    std::cerr << "rigcal simulate: --mode: expected stop-and-go | continuous | vehicle-loop, found '" << o.mode << "'\n";
    return kUsage;
  }
  if (o.stop_scan_s > 0.0) {
    // A stop-and-go capture integrates each lidar for this long at every stop (a rosette lidar
    // fills its field over about a second); the rig is still, so it is one scan per stop.
    if (s.sweep.mode != sim::SweepMode::kStopAndGo) {
      std::cerr << "rigcal simulate: --stop-scan-s needs --mode stop-and-go\n";
      return kUsage;
    }
    if (s.sweep.record_between_stops) {
      std::cerr << "rigcal simulate: --stop-scan-s and --record-between-stops exclude each other\n";
      return kUsage;
    }
    for (auto& l : s.rig.lidars) l.model.scan_period_s = o.stop_scan_s;
  }
  if (s.sweep.record_between_stops && s.sweep.mode != sim::SweepMode::kStopAndGo) {
    std::cerr << "rigcal simulate: --record-between-stops needs --mode stop-and-go\n";
    return kUsage;
  }
  if (!sim::parseSceneKind(o.scene, &s.scene.kind)) {
    std::cerr << "rigcal simulate: --scene: expected room | outdoor | corridor | field, found '" << o.scene << "'\n";
    return kUsage;
  }
  if (!o.axis_offset.empty()) s.sweep.axis_offset_m = Vec3(o.axis_offset[0], o.axis_offset[1], 0.0);
  if (!sim::parseErrorPreset(o.errors, &s.errors)) {
    std::cerr << "rigcal simulate: --errors: expected none | realistic, found '" << o.errors << "'\n";
    return kUsage;
  }
  {
    bool* flags[] = {&s.errors.beam_intrinsics, &s.errors.range_model, &s.errors.mixed_pixels,
                     &s.errors.surfaces, &s.errors.scan_level};
    const char* names[] = {"beam-intrinsics", "range-model", "mixed-pixels", "surfaces", "scan-level"};
    for (int i = 0; i < 5; ++i) {
      const std::string& v = o.error_source[names[i]];
      if (v.empty()) continue;
      if (v != "on" && v != "off") {
        std::cerr << "rigcal simulate: --error-" << names[i] << ": expected on | off, found '" << v << "'\n";
        return kUsage;
      }
      *flags[i] = v == "on";
    }
  }
  s.noise.dropout = !o.no_dropout;
  s.num_threads = o.threads;
  if (o.init_error_deg < 0 || o.init_error_m < 0) {
    std::cerr << "rigcal simulate: --init-error-deg and --init-error-m must be >= 0\n";
    return kUsage;
  }

  // The settings as a whole, before anything is removed or simulated.
  if (std::string why; !s.isValid(&why)) {
    std::cerr << "rigcal simulate: " << why << "\n";
    return kUsage;
  }

  const fs::path out(o.out);
  const fs::path sweep_dir = out / "sweep";
  std::error_code ec;
  if (fs::exists(sweep_dir) && !fs::is_empty(sweep_dir)) {
    if (!o.force) {
      std::cerr << "rigcal simulate: " << sweep_dir.string()
                << " exists and is not empty (pass --force to replace it)\n";
      return kUsage;
    }
    fs::remove_all(sweep_dir, ec);
  }

  const sim::SimulationResult result = sim::simulate(s);
  if (!result.ok) {
    std::cerr << "rigcal simulate: " << result.message << "\n";
    return kUsage;
  }
  const double t_sim = std::chrono::duration<double>(Clock::now() - t_start).count();

  std::size_t files = 0, points = 0;
  std::string error;
  for (const sim::SimulatedLidar& l : result.lidars) {
    const fs::path dir = sweep_dir / l.name;
    fs::create_directories(dir, ec);
    if (ec) {
      std::cerr << "rigcal simulate: cannot create " << dir.string() << ": " << ec.message() << "\n";
      return kData;
    }
    for (const Scan& scan : l.scans) {
      const fs::path file = dir / (std::to_string(scan.stamp_ns) + ".pcd");
      if (!io::writeSweepPcd(file.string(), scan, &error)) {
        std::cerr << "rigcal simulate: " << error << "\n";
        return kData;
      }
      ++files;
      points += scan.size();
    }
  }

  sim::GroundTruthInfo info;
  info.rig_name = s.rig.name;
  info.sweep_mode = sim::sweepModeName(s.sweep.mode);
  info.seed = s.seed;
  info.command = o.command;
  const fs::path gt = out / "ground_truth.yaml", config = out / "config.yaml";
  if (!sim::writeGroundTruth(gt.string(), result, info, &error)) {
    std::cerr << "rigcal simulate: " << error << "\n";
    return kData;
  }
  std::map<std::string, sim::InitialExtrinsic> initial;
  for (std::size_t k = 0; k < result.lidars.size(); ++k) {
    const sim::SimulatedLidar& l = result.lidars[k];
    sim::InitialExtrinsic guess;
    guess.automatic = o.init_auto;
    guess.T_B_L = sim::perturbExtrinsic(l.T_B_L, o.init_error_deg, o.init_error_m,
                                        sim::mixSeed(s.seed, 0xc0ffee, k));
    initial[l.name] = guess;
  }
  if (!sim::writeCalibrationConfig(config.string(), "sweep/", result, initial, &error)) {
    std::cerr << "rigcal simulate: " << error << "\n";
    return kData;
  }
  const double t_total = std::chrono::duration<double>(Clock::now() - t_start).count();

  std::cout << "rigcal simulate: rig " << s.rig.name << ", scene " << result.scene_name << ", "
            << info.sweep_mode << ", seed " << s.seed << "\n";
  for (const sim::SimulatedLidar& l : result.lidars) {
    std::size_t n = 0;
    for (const Scan& scan : l.scans) n += scan.size();
    std::cout << "  " << l.name << (l.name == result.base_lidar ? " (base)" : "") << ": "
              << l.scans.size() << " scans, " << n << " points, noise " << l.range_sigma_m
              << " m / " << l.angle_sigma_deg << " deg\n";
  }
  std::cout << "  " << result.keyframe_stamps_ns.size() << " keyframes, " << result.planes.size()
            << " scene planes, " << points << " points in " << files << " files\n"
            << "wrote " << sweep_dir.string() << "/<lidar>/<stamp_ns>.pcd\n"
            << "wrote " << gt.string() << "\n"
            << "wrote " << config.string() << " (initial extrinsics: "
            << (o.init_auto ? std::string("auto") : std::to_string(o.init_error_deg) + " deg / " +
                                                         std::to_string(o.init_error_m) + " m off the truth")
            << ")\n"
            << "time: simulate " << t_sim << " s, total " << t_total << " s\n";
  return kOk;
}
}  // namespace

Command registerSimulate(CLI::App& parent, int argc, char** argv) {
  auto o = std::make_shared<SimulateOptions>();
  o->command = canonicalCommand(argc, argv);
  sim::SimulationSettings& s = o->settings;
  CLI::App* app = parent.add_subcommand(
      "simulate",
      "Simulate a rig sweep: writes <out>/sweep/<lidar>/<stamp_ns>.pcd (fields x y z intensity t\n"
      "plane_id), <out>/ground_truth.yaml (true extrinsics, poses, keyframes, noise) and\n"
      "<out>/config.yaml (a calibration config whose initial extrinsics are the truth perturbed\n"
      "by --init-error-deg / --init-error-m). The same options and --seed write the same bytes.");
  app->add_option("--rig", o->rig, "rig file (configs/rigs/*.yaml) or built-in rig name (car-roof-4, mid100-avia)")
      ->required();
  app->add_option("--out,-o", o->out, "output directory")->required();
  app->add_option("--scene", o->scene, "scene: room | outdoor | corridor | field")->capture_default_str();
  app->add_option("--scene-length-m", s.scene.length_m, "room/corridor length; outdoor/field extent scale [m]")
      ->capture_default_str();
  app->add_option("--scene-width-m", s.scene.width_m, "room/corridor width [m]")->capture_default_str();
  app->add_option("--scene-height-m", s.scene.height_m, "room ceiling / corridor wall height [m]")
      ->capture_default_str();
  app->add_flag("!--no-clutter", s.scene.clutter, "leave out pillars, furniture, poles and cars");
  app->add_option("--mode", o->mode, "sweep: stop-and-go | continuous | vehicle-loop")->capture_default_str();
  app->add_option("--stops", s.sweep.stops, "stop-and-go: number of stops")->capture_default_str();
  app->add_option("--sweep-angle-deg", s.sweep.sweep_angle_deg, "total turn of the turntable / arc of the loop [deg]")
      ->capture_default_str();
  app->add_option("--stop-interval-s", s.sweep.stop_interval_s, "stop-and-go: time between stops [s]")
      ->capture_default_str();
  app->add_option("--stop-angles-deg", o->stop_angles,
                  "stop-and-go: explicit yaw of every stop, comma-separated, relative to the first [deg] "
                  "(replaces --stops / --sweep-angle-deg)")
      ->delimiter(',');
  app->add_option("--gap-deg", o->gap_deg,
                  "stop-and-go: --stops stops --sweep-angle-deg/--stops apart, except one step of this size [deg]");
  app->add_option("--gap-after", o->gap_after,
                  "stop-and-go: the --gap-deg step follows this stop (0-based; default the middle stop)");
  app->add_option("--base-lidar", o->base_lidar,
                  "use this lidar of the rig as the base (extrinsics re-expressed in its frame)");
  app->add_option("--exclude-lidar", o->exclude, "leave this lidar of the rig out (repeatable)");
  app->add_option("--stop-scan-s", o->stop_scan_s,
                  "stop-and-go: every lidar scans this long at each stop (0 = each lidar's scan_period_s) [s]")
      ->check(CLI::NonNegativeNumber);
  app->add_flag("--record-between-stops", s.sweep.record_between_stops,
                "stop-and-go: the lidars keep scanning while the turntable moves between stops (one continuous "
                "recording; the config asks for keyframes.stop_detection)");
  app->add_option("--move-s", s.sweep.move_s,
                  "stop-and-go with --record-between-stops: time the turntable takes from one stop to the next [s]")
      ->capture_default_str();
  app->add_option("--rate-deg-s", s.sweep.rate_deg_s, "continuous: turntable yaw rate [deg/s]")
      ->capture_default_str();
  app->add_option("--axis-offset-m", o->axis_offset,
                  "turntable axis x y in the base frame at the first stop [m] (default -0.9 0.35)")
      ->expected(2);
  app->add_option("--wobble-deg", s.sweep.wobble_deg, "roll/pitch wobble amplitude of the platform [deg]")
      ->capture_default_str();
  app->add_option("--loop-radius-m", s.sweep.loop_radius_m, "vehicle-loop: circle radius [m]")->capture_default_str();
  app->add_option("--loop-speed-m-s", s.sweep.loop_speed_m_s, "vehicle-loop: speed [m/s]")->capture_default_str();
  app->add_option("--keyframe-every", s.sweep.keyframe_every,
                  "continuous / vehicle-loop: every n-th base scan is a keyframe")
      ->capture_default_str();
  app->add_option("--noise-scale", s.noise.scale, "multiplies every lidar's range and angle noise (0 = none)")
      ->capture_default_str();
  app->add_flag("--no-dropout", o->no_dropout, "no random dropout of returns");
  app->add_option("--errors", o->errors,
                  "error sources beyond the point noise: none | realistic (all five below, docs/simulator.md)")
      ->capture_default_str();
  for (const char* source : {"beam-intrinsics", "range-model", "mixed-pixels", "surfaces", "scan-level"}) {
    app->add_option(std::string("--error-") + source, o->error_source[source],
                    std::string("on | off: this error source, whatever --errors says (docs/simulator.md)"));
  }
  app->add_option("--seed", s.seed, "random seed: same seed, same bytes")->capture_default_str();
  app->add_option("--init-error-deg", o->init_error_deg,
                  "rotation error of the config's initial extrinsics, random axis from the seed [deg]")
      ->capture_default_str();
  app->add_option("--init-error-m", o->init_error_m,
                  "translation error of the config's initial extrinsics, random direction [m]")
      ->capture_default_str();
  app->add_flag("--init-auto", o->init_auto, "write `initial_extrinsic: auto` instead of a perturbed truth");
  app->add_option("--threads", o->threads, "threads (the output does not depend on it)")->capture_default_str();
  app->add_flag("--force", o->force, "replace an existing <out>/sweep");
  return Command{app, [o]() { return run(*o); }};
}

}  // namespace rigcal::app

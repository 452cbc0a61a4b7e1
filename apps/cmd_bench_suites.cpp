// `rigcal bench --suite association|registration|pipeline [--quick] [--json]`: the suites of
// lib/pipeline/bench_suites.h, as tables or one JSON object (docs/benchmarks-suites.md). Not a
// subcommand of its own: cmd_bench.cpp dispatches here.
#include "bench_suites.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"
#include "rigcal/core/error.h"
#include "rigcal/bench/read_throughput.h"
#include "rigcal/bench/suites.h"

namespace rigcal::app {

namespace {

using nlohmann::json;

json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

/// v rounded to 4 significant digits (for table cells; the raw numbers stay at the top level).
json cell(double v) {
  if (!std::isfinite(v)) return json(nullptr);
  if (v == 0.0) return json(0.0);
  const double scale = std::pow(10.0, 3 - static_cast<int>(std::floor(std::log10(std::fabs(v)))));
  return json(std::round(v * scale) / scale);
}

json table(const std::string& title, const std::vector<std::string>& columns, const json& rows) {
  return json{{"title", title}, {"columns", columns}, {"rows", rows}};
}

json timing(const bench::Timing& t) { return json{{"cpu_s", number(t.cpu_s)}, {"wall_s", number(t.wall_s)}}; }
json error(const bench::PoseError& e) { return json{{"deg", number(e.deg)}, {"m", number(e.m)}}; }

// ---- association ----

json associationJson(bool quick) {
  bench::AssociationSuiteSettings s;
  if (quick) {
    s.sample_stops = 6;
    s.synthetic_stops = 4;
    s.repeats = 3;
  }
  const bench::AssociationSuiteResult r = bench::runAssociationSuite(s);
  json j;
  j["settings"] = {{"sample_stops", s.sample_stops}, {"synthetic_stops", s.synthetic_stops},
                   {"repeats", s.repeats},           {"knn", s.knn},
                   {"knn_planarity", s.knn_planarity}};
  json cases = json::array(), rows = json::array();
  for (const auto& c : r.cases) {
    cases.push_back({{"name", c.name},
                     {"scans", c.scans},
                     {"points", c.points},
                     {"voxel", timing(c.voxel)},
                     {"kdtree", timing(c.kdtree)},
                     {"ratio_cpu", number(c.ratio_cpu)},
                     {"ratio_wall", number(c.ratio_wall)},
                     {"voxel_features", c.voxel_features},
                     {"voxel_points_used", c.voxel_points_used},
                     {"voxel_purity", c.voxel_purity < 0 ? json(nullptr) : number(c.voxel_purity)},
                     {"kdtree_planar", c.kdtree_planar},
                     {"kdtree_purity", c.kdtree_purity < 0 ? json(nullptr) : number(c.kdtree_purity)}});
    rows.push_back({c.name, c.scans, c.points, cell(c.voxel.cpu_s), cell(c.kdtree.cpu_s), cell(c.ratio_cpu),
                    cell(c.ratio_wall), c.voxel_features, c.voxel_points_used,
                    c.voxel_purity < 0 ? json("-") : cell(c.voxel_purity), c.kdtree_planar,
                    c.kdtree_purity < 0 ? json("-") : cell(c.kdtree_purity)});
  }
  j["cases"] = cases;
  if (!r.cases.empty()) j["speedup_vs_kdtree"] = number(r.cases.front().ratio_cpu);
  j["tables"] = json::array(
      {table("Association: rigcal voxel association vs PCL k-d tree build + " + std::to_string(s.knn) +
                 "-NN plane fit (median of " + std::to_string(s.repeats) + " alternating runs, 1 thread)",
             {"input", "scans", "points", "voxel CPU [s]", "k-d tree CPU [s]", "ratio CPU", "ratio wall",
              "features", "points in features", "voxel purity", "planar k-NN points", "k-NN purity"},
             rows)});
  j["notes"] = json::array(
      {"ratio = k-d tree time / voxel time, measured pair by pair in one process (> 1: rigcal faster).",
       "The sample sweep is regenerated in-process with the settings of sample_data/README.md (the first "
       "sample_stops stops); the synthetic case is the outdoor scene with the same rig.",
       "Voxel purity: share of clustered points whose simulator plane_id is their feature's majority label. "
       "k-NN purity: share of the neighbours of planar k-NN neighbourhoods on the query point's plane. "
       "They measure the same thing (points grouped onto one true plane) at different granularity.",
       "The k-d tree baseline yields one tiny plane per point and must be redone every iteration of a "
       "point-to-plane ICP; the voxel association gives whole-plane clusters once per round."});
  j["total_s"] = number(r.total_s);
  return j;
}

// ---- registration ----

json registrationJson(bool quick) {
  bench::RegistrationSuiteSettings s;
  s.gicp.max_iterations = s.icp.max_iterations;
  s.gicp.max_correspondence_distance_m = s.icp.max_correspondence_distance_m;
  if (quick) {
    s.sample_stops = 6;
    s.pairs_per_kind = 1;
    s.repeats = 2;
    s.solver_points = {100, 1000, 10000};
  }
  const bench::RegistrationSuiteResult r = bench::runRegistrationSuite(s);
  json j;
  j["settings"] = {{"sample_stops", s.sample_stops},       {"pairs_per_kind", s.pairs_per_kind},
                   {"start_error_deg", s.start_error_deg}, {"start_error_m", s.start_error_m},
                   {"voxel_m", s.voxel_m},                 {"repeats", s.repeats},
                   {"max_iterations", s.icp.max_iterations},
                   {"max_correspondence_distance_m", s.icp.max_correspondence_distance_m}};
  json solvers = json::array(), solver_rows = json::array();
  for (const auto& v : r.solvers) {
    solvers.push_back({{"solver", v.solver}, {"points", v.points}, {"cpu_s", number(v.median_s)},
                       {"error", error(v.error)}});
    solver_rows.push_back({v.solver, v.points, cell(1e6 * v.median_s), cell(v.error.deg), cell(1e3 * v.error.m)});
  }
  json pairs = json::array(), pair_rows = json::array();
  for (const auto& p : r.pairs) {
    json methods = json::object();
    for (const auto& m : p.methods) {
      methods[m.method] = {{"time", timing(m.time)}, {"error", error(m.error)}, {"iterations", m.iterations},
                           {"status", m.status}};
      pair_rows.push_back({p.name, m.method, p.source_points, cell(1e3 * m.time.cpu_s), m.iterations,
                           cell(m.error.deg), cell(1e3 * m.error.m), m.status});
    }
    pairs.push_back({{"name", p.name}, {"source_points", p.source_points}, {"target_points", p.target_points},
                     {"start", error(p.start)}, {"methods", methods}});
  }
  json summary = json::object(), summary_rows = json::array();
  double gicp_cpu = 0.0;
  for (const auto& m : r.summary)
    if (m.method == "pcl_gicp") gicp_cpu = m.median_cpu_s;
  for (const auto& m : r.summary) {
    summary[m.method] = {{"median_cpu_s", number(m.median_cpu_s)},
                         {"max_error_deg", number(m.max_error_deg)},
                         {"max_error_m", number(m.max_error_m)},
                         {"median_error_deg", number(m.median_error_deg)},
                         {"median_error_m", number(m.median_error_m)}};
    j["max_error_deg_" + m.method] = number(m.max_error_deg);
    j["max_error_m_" + m.method] = number(m.max_error_m);
    if (m.method != "pcl_gicp") j["speedup_vs_gicp_" + m.method] = number(gicp_cpu / m.median_cpu_s);
    summary_rows.push_back({m.method, cell(1e3 * m.median_cpu_s), cell(gicp_cpu / m.median_cpu_s),
                            cell(m.median_error_deg), cell(m.max_error_deg), cell(1e3 * m.median_error_m),
                            cell(1e3 * m.max_error_m)});
  }
  j["solvers"] = solvers;
  j["pairs"] = pairs;
  j["summary"] = summary;
  j["tables"] = json::array(
      {table("Closed-form solvers on known correspondences (cross-covariance + solve, CPU per call)",
             {"solver", "points", "CPU [us]", "error [deg]", "error [mm]"}, solver_rows),
       table("Pairwise registration on sample scans, summary over pairs (start " + cell(s.start_error_deg).dump() +
                 " deg / " + cell(s.start_error_m).dump() + " m off the truth)",
             {"method", "median CPU [ms]", "GICP time / this", "median error [deg]", "max error [deg]",
              "median error [mm]", "max error [mm]"},
             summary_rows),
       table("Pairwise registration per pair (median of alternating repeats)",
             {"pair", "method", "source points", "CPU [ms]", "iterations", "error [deg]", "error [mm]", "status"},
             pair_rows)});
  j["notes"] = json::array(
      {"Every method gets the same downsampled scans (voxel " + cell(s.voxel_m).dump() +
           " m), the same start, the same 1 m correspondence gate and iteration cap; times include building "
           "the target's k-d tree (and normals / GICP covariances), as each method needs them.",
       "Pairs: consecutive stops of the base lidar (15 deg apart) and a non-base lidar onto the base lidar "
       "at one stop (truth: T_base_lidar).",
       "Solver table: the sample's base-lidar world points moved by a known 20 deg / 1 m transform with "
       "1 cm noise; the error is that of the least-squares optimum (noise-limited), identical for exact solvers."});
  j["total_s"] = number(r.total_s);
  return j;
}

// ---- pipeline ----

json lidarErrors(const bench::CalibrationErrors& e) {
  json o = json::object();
  for (std::size_t i = 0; i < e.lidars.size(); ++i)
    o[e.lidars[i]] = {{"initial", error(e.initial[i])}, {"final", error(e.final[i])}};
  return o;
}

// The stage names of both runs, in run order (a name only the second run has follows the one
// before it in that run).
std::vector<std::string> stageUnion(const std::vector<bench::PipelineStage>& a,
                                    const std::vector<bench::PipelineStage>& b) {
  std::vector<std::string> names;
  for (const auto& st : a) names.push_back(st.name);
  auto at = names.begin();
  for (const auto& st : b) {
    const auto found = std::find(names.begin(), names.end(), st.name);
    at = found != names.end() ? found + 1 : names.insert(at, st.name) + 1;
  }
  return names;
}

json stageSeconds(const std::vector<bench::PipelineStage>& stages, const std::string& name) {
  for (const auto& st : stages)
    if (st.name == name) return cell(st.wall_s);
  return nullptr;
}

json realSweepRun(const bench::RealSweepRun& r) {
  json stages = json::array();
  for (const auto& st : r.stages) stages.push_back({{"name", st.name}, {"wall_s", number(st.wall_s)}});
  return {{"name", r.name},     {"time", timing(r.time)},         {"peak_rss_bytes", number(r.peak_rss_bytes)},
          {"status", r.status}, {"keyframes", r.keyframes},       {"stages", stages}};
}

// The real sweep's part of the pipeline suite: raw numbers into j, its tables and notes appended.
void addRealSweep(const bench::RealSweepResult& r, int threads, json* j, json* tables, json* notes) {
  json errors = json::object(), error_rows = json::array();
  for (std::size_t k = 0; k < r.auto_vs_config.size(); ++k) {
    errors[r.from_config.lidars[k]] = error(r.auto_vs_config[k]);
    error_rows.push_back({r.from_config.lidars[k], cell(r.auto_vs_config[k].deg), cell(1e3 * r.auto_vs_config[k].m)});
  }
  (*j)["real_sweep"] = {{"dir", r.dir},
                        {"repetitions", r.repetitions},
                        {"runs", json::array({realSweepRun(r.from_config), realSweepRun(r.from_auto)})},
                        {"auto_vs_config", errors},
                        {"cpu_ratio_auto_to_config", number(r.cpu_ratio)}};
  json stage_rows = json::array();
  for (const std::string& name : stageUnion(r.from_config.stages, r.from_auto.stages))
    stage_rows.push_back({StageTiming{name, 0.0}.tableName(), stageSeconds(r.from_config.stages, name),
                          stageSeconds(r.from_auto.stages, name)});
  json run_rows = json::array();
  for (const bench::RealSweepRun* run : {&r.from_config, &r.from_auto})
    run_rows.push_back({run->name, cell(run->time.cpu_s), cell(run->time.wall_s),
                        run->peak_rss_bytes < 0.0 ? json(nullptr) : cell(run->peak_rss_bytes / 1e6), run->status});
  run_rows.push_back({"auto / config start (CPU)", cell(r.cpu_ratio), nullptr, nullptr, ""});
  const std::string name = std::filesystem::path(r.dir).filename().string();
  const std::string what = name + " (" + std::to_string(r.from_config.keyframes) + " keyframes, " +
                           std::to_string(threads) + " thread" + (threads == 1 ? "" : "s") + ")";
  tables->push_back(table("Real sweep " + what + ": time per stage, from the config's start and from auto (wall)",
                          {"stage", "config start [s]", "auto [s]"}, stage_rows));
  tables->push_back(table("Real sweep " + what + ": end to end (read + calibrate())",
                          {"run", "CPU [s]", "wall [s]", "peak RSS [MB]", "status"}, run_rows));
  tables->push_back(table("Real sweep " + what + ": the auto result from the config start's",
                          {"lidar", "[deg]", "[mm]"}, error_rows));
  notes->push_back("Real sweep " + r.dir + ": config.yaml as it is, then with every non-base lidar's "
                   "initial_extrinsic: auto (poses and everything else unchanged), " +
                   std::to_string(r.repetitions) + " times each, alternating; each run is its repetition with "
                   "the least CPU. Peak RSS is the process's VmHWM, reset before each run.");
}

json pipelineJson(bool quick, const std::string& real_sweep) {
  bench::PipelineSuiteSettings s;
  s.sample_dir = bench::findSampleData();
  if (s.sample_dir.empty()) throw Error(ErrorKind::kUsage, "sample_data not found: set RIGCAL_SAMPLE_DATA");
  if (quick) {
    s.stop_stride = 1;
    s.max_stops = 6;
    s.icp.max_rounds = 6;
    s.icp.scan_voxel_m = 0.2;
  }
  const bench::PipelineSuiteResult r = bench::runPipelineSuite(s);
  json j;
  j["settings"] = {{"sample_dir", s.sample_dir},        {"stop_stride", s.stop_stride},
                   {"max_stops", s.max_stops},          {"threads", s.num_threads},
                   {"icp_max_rounds", s.icp.max_rounds}, {"icp_scan_voxel_m", s.icp.scan_voxel_m},
                   {"icp_convergence_deg", s.icp.convergence_deg}, {"icp_convergence_m", s.icp.convergence_m}};
  j["keyframes"] = r.keyframes;
  json stages = json::array(), stage_rows = json::array();
  double stage_sum = 0.0;
  for (const auto& st : r.stages) {
    stages.push_back({{"name", st.name}, {"wall_s", number(st.wall_s)}});
    stage_rows.push_back({st.name, cell(st.wall_s)});
    if (!StageTiming{st.name, st.wall_s}.isPart()) stage_sum += st.wall_s;
  }
  j["stages"] = stages;
  json ba = json::array(), ba_rows = json::array();
  for (const auto& st : r.ba_stages) {
    ba.push_back({{"name", st.name}, {"wall_s", number(st.wall_s)}});
    ba_rows.push_back({st.name, cell(st.wall_s)});
  }
  j["ba_stages"] = ba;
  j["rigcal"] = {{"time", timing(r.rigcal)}, {"outputs", timing(r.outputs)}, {"status", r.rigcal_status},
                 {"iterations", r.rigcal_iterations}, {"errors", lidarErrors(r.rigcal_errors)},
                 {"max_error_deg", number(r.rigcal_errors.max_deg)}, {"max_error_m", number(r.rigcal_errors.max_m)}};
  json rounds = json::array();
  for (const auto& rr : r.icp.rounds)
    rounds.push_back({{"max_change_deg", number(rr.max_change_deg)}, {"max_change_m", number(rr.max_change_m)},
                      {"extrinsic_step", timing(rr.extrinsic_step)}, {"pose_step", timing(rr.pose_step)}});
  j["icp_calibration"] = {{"time", timing(r.icp.total)}, {"preprocessing", timing(r.icp.preprocessing)},
                          {"rounds", rounds}, {"converged", r.icp.converged}, {"gicp_calls", r.icp.gicp_calls},
                          {"errors", lidarErrors(r.icp_errors)},
                          {"max_error_deg", number(r.icp_errors.max_deg)}, {"max_error_m", number(r.icp_errors.max_m)}};
  j["max_error_deg_rigcal"] = number(r.rigcal_errors.max_deg);
  j["max_error_m_rigcal"] = number(r.rigcal_errors.max_m);
  j["max_error_deg_icp_calibration"] = number(r.icp_errors.max_deg);
  j["max_error_m_icp_calibration"] = number(r.icp_errors.max_m);
  // rigcal's optimisation (association + BA + covariance) against the baseline's optimisation
  // (GICP preprocessing + rounds); reading the capture is common to both and left out.
  double rigcal_opt = r.rigcal.cpu_s;
  if (!r.stages.empty()) rigcal_opt -= r.stages.front().wall_s * (r.rigcal.cpu_s / std::max(r.rigcal.wall_s, 1e-9));
  j["speedup_vs_icp_calibration"] = number(r.icp.total.cpu_s / rigcal_opt);
  stage_rows.push_back({"total calibrate() + outputs", cell(r.rigcal.wall_s + r.outputs.wall_s)});

  json cmp_rows = json::array();
  for (std::size_t i = 0; i < r.rigcal_errors.lidars.size(); ++i) {
    const auto& a = r.rigcal_errors;
    const auto& b = r.icp_errors;
    cmp_rows.push_back({a.lidars[i], cell(a.initial[i].deg), cell(1e3 * a.initial[i].m), cell(a.final[i].deg),
                        cell(1e3 * a.final[i].m), cell(b.final[i].deg), cell(1e3 * b.final[i].m)});
  }
  json time_rows = json::array(
      {{"rigcal calibrate()", cell(r.rigcal.cpu_s), cell(r.rigcal.wall_s), r.rigcal_iterations, r.rigcal_status},
       {"ICP-based (PCL GICP)", cell(r.icp.total.cpu_s), cell(r.icp.total.wall_s),
        static_cast<int>(r.icp.rounds.size()), r.icp.converged ? "converged" : "round cap"}});
  j["tables"] = json::array(
      {table("Pipeline breakdown of rigcal calibrate() on sample_data (" + std::to_string(r.keyframes) +
                 " keyframes, " + std::to_string(s.num_threads) + " thread, wall time)",
             {"stage", "wall [s]"}, stage_rows),
       table("rigcal calibrate(): each BA stage (its re-association + LM solve; part of the association and "
             "optimisation rows above)",
             {"stage", "wall [s]"}, ba_rows),
       table("rigcal vs ICP-based calibration: time (same capture, same start)",
             {"method", "CPU [s]", "wall [s]", "iterations / rounds", "status"}, time_rows),
       table("rigcal vs ICP-based calibration: per-lidar error against ground_truth.yaml",
             {"lidar", "start [deg]", "start [mm]", "rigcal [deg]", "rigcal [mm]", "ICP-based [deg]",
              "ICP-based [mm]"},
             cmp_rows)});
  json tables = j["tables"];
  json notes = json::array(
      {"rigcal calibrate() times include reading the sweep, keyframes and the ICP initial trajectory "
       "(first stage row); the ICP-based baseline starts from that same capture and the same initial "
       "extrinsics, so its time excludes the read. speedup_vs_icp_calibration compares the baseline's CPU "
       "time with rigcal's CPU time minus the read (scaled from its wall share).",
       "ICP-based calibration: per round, every non-base keyframe scan registered with PCL GICP to "
       "the map of all base scans (extrinsic = mean over keyframes), then every base scan but the first "
       "registered to the map of all other keyframes' scans of all lidars; until no extrinsic or pose moves "
       "more than " + cell(s.icp.convergence_deg).dump() + " deg / " + cell(1e3 * s.icp.convergence_m).dump() +
           " mm, at most " + std::to_string(s.icp.max_rounds) + " rounds. Scans downsampled at " +
           cell(s.icp.scan_voxel_m).dump() + " m.",
       "Stage rows are the runtime entries calibrate() records; they need not add up to the total (the "
       "before/after residual statistics are not timed separately). Sum of rows: " + cell(stage_sum).dump() + " s."});
  // The real sweep: given, found beside the source tree, or none (a note says so).
  const std::string real_dir = real_sweep.empty() ? bench::findRealSweep() : real_sweep == "none" ? "" : real_sweep;
  if (quick) {
    notes.push_back("Real sweep: not run with --quick.");
  } else if (real_dir.empty()) {
    notes.push_back("Real sweep: none found (--real-sweep DIR or $RIGCAL_REAL_SWEEP).");
  } else {
    addRealSweep(bench::runRealSweep(real_dir, s.num_threads), s.num_threads, &j, &tables, &notes);
  }
  j["tables"] = tables;
  j["notes"] = notes;
  j["total_s"] = number(r.total_s);
  return j;
}

// ---- read ----

json readJson(bool quick) {
  bench::ReadSuiteSettings s;
  if (quick) {
    s.scans = 10;
    s.points = 50'000;
  }
  const bench::ReadSuiteResult r = bench::runReadSuite(s);
  json j;
  j["settings"] = {{"scans", s.scans}, {"points_per_scan", s.points}, {"repeats", s.repeats}};
  json formats = json::array(), rows = json::array();
  for (const auto& f : r.formats) {
    formats.push_back({{"name", f.name}, {"points", f.points}, {"bytes", f.bytes}, {"cpu_s", number(f.cpu_s)},
                       {"wall_s", number(f.wall_s)}, {"points_per_s", number(f.points_per_s)},
                       {"ratio_to_sweep_directory", number(f.ratio)}, {"checksum", number(f.checksum)},
                       {"stream_peak_extra_bytes", f.stream_peak_ratio < 0.0 ? json() : number(f.stream_peak_extra_bytes)},
                       {"keyframe_bytes", number(f.keyframe_bytes)},
                       {"stream_peak_to_keyframe", f.stream_peak_ratio < 0.0 ? json() : number(f.stream_peak_ratio)}});
    rows.push_back({f.name, f.points, cell(f.bytes / 1e6), cell(f.cpu_s), cell(f.wall_s), cell(f.points_per_s / 1e6),
                    cell(f.ratio), f.stream_peak_ratio < 0.0 ? json() : cell(f.stream_peak_ratio)});
  }
  j["formats"] = formats;
  double worst = 1e300;
  for (std::size_t i = 1; i < r.formats.size(); ++i) worst = std::min(worst, r.formats[i].ratio);
  j["min_ratio_bag_to_sweep_directory"] = number(r.formats.size() > 1 ? worst : 0.0);
  j["tables"] = json::array({table("Read throughput: io::loadCapture of the same " + std::to_string(s.scans) + " x " +
                                       std::to_string(s.points) + " points (x y z intensity time, float32), median of " +
                                       std::to_string(s.repeats) + " alternating passes, 1 thread",
                                   {"input", "points", "size [MB]", "CPU [s]", "wall [s]", "Mpoints/s (CPU)",
                                    "ratio to sweep directory", "streaming peak / keyframe"},
                                   rows)});
  j["notes"] = json::array(
      {"Each pass is a full io::loadCapture from a config (decode, range filter, per-point time), as rigcal "
       "calibrate reads its capture; the files are written once beforehand (PCD by io::writeSweepPcd, the bags by "
       "the benchmark's own writers, bench/src/read_throughput_writers.cpp) and are in the page cache.",
       "Streaming peak / keyframe: one more pass per format through io::openScanSource, each scan dropped once "
       "decoded (how the stop-detection passes read a recording): the process's peak resident memory during the pass "
       "above its resident memory before it (VmHWM after a reset through /proc/self/clear_refs), over one keyframe's "
       "points as decoded (one scan, 20 bytes a point). '-' where the kernel does not allow the reset.",
       "Compressed chunks: one chunk per scan, compressed whole by libzstd (level 3), liblz4 (LZ4 frame, default "
       "preferences) or libbz2 (block size 9)."});
  j["total_s"] = number(r.total_s);
  return j;
}

std::string text(const json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_null()) return "-";
  return v.dump();
}

void printTables(const json& j) {
  for (const auto& t : j.at("tables")) {
    std::printf("%s\n", t.at("title").get<std::string>().c_str());
    const auto& cols = t.at("columns");
    std::vector<std::size_t> width;
    for (const auto& c : cols) width.push_back(text(c).size());
    for (const auto& row : t.at("rows"))
      for (std::size_t i = 0; i < row.size() && i < width.size(); ++i) width[i] = std::max(width[i], text(row[i]).size());
    const auto line = [&](const json& cells) {
      std::string s;
      for (std::size_t i = 0; i < cells.size() && i < width.size(); ++i) {
        std::string c = text(cells[i]);
        c.resize(width[i], ' ');
        s += (i ? "  " : "  ") + c;
      }
      std::printf("%s\n", s.c_str());
    };
    line(cols);
    for (const auto& row : t.at("rows")) line(row);
    std::printf("\n");
  }
  for (const auto& n : j.at("notes")) std::printf("- %s\n", n.get<std::string>().c_str());
}

}  // namespace

int runBenchSuite(const std::string& suite, bool quick, bool json_output, const std::string& real_sweep) {
  json j;
  if (suite == "association")
    j = associationJson(quick);
  else if (suite == "read")
    j = readJson(quick);
  else if (suite == "registration")
    j = registrationJson(quick);
  else if (suite == "pipeline") {
    try {
      j = pipelineJson(quick, real_sweep);
    } catch (const Error& e) {
      if (e.kind() != ErrorKind::kUsage) throw;
      std::cerr << "rigcal bench: " << e.what() << "\n";
      return kUsage;
    }
  } else {
    std::cerr << "rigcal bench: unknown suite '" << suite << "' (solver, association, registration, pipeline, read)\n";
    return kUsage;
  }
  json out;
  out["suite"] = suite;
  out["quick"] = quick;
  for (auto it = j.begin(); it != j.end(); ++it) out[it.key()] = it.value();
  if (json_output)
    std::cout << out.dump(2) << "\n";
  else
    printTables(out);
  return kOk;
}

}  // namespace rigcal::app

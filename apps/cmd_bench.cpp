// `rigcal bench --suite solver|association|registration|pipeline|read [--quick] [--json]`. The solver
// suite (here): rigcal's joint iteration against the per-point (BALM), 4-point (mlcc-style) and
// Ceres plane-adjustment baselines on the same associations and start, on the sample sweep (or,
// with --quick, a synthetic rig), plus scaling runs (docs/benchmarks.md "Solver"). The other
// suites are runBenchSuite (apps/bench_suites.h). Exit 0 ok, 1 usage (unknown suite), 2 data.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "commands.h"
#include "rigcal/core/error.h"
#include "rigcal/bench/baselines.h"
#if __has_include("bench_suites.h")
#include "bench_suites.h"
#define RIGCAL_HAVE_BENCH_SUITES 1
#endif

namespace rigcal::app {

namespace {

struct BenchOptions {
  std::string suite = "solver";
  bool quick = false;
  bool json = false;
  std::string sample_data = "sample_data";  ///< folder with config.yaml and ground_truth.yaml
  std::string real_sweep;                   ///< pipeline suite: "" = bench::findRealSweep(), "none" = skip
};

nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

bench::SolverSuiteSettings solverSettings(const BenchOptions& o) {
  bench::SolverSuiteSettings s;
  s.scaling_size_scene.points_per_cluster = 10;
  if (o.quick) {
    // Synthetic scene, small enough for 45 s with every method and the scaling runs.
    s.scene.keyframes = 8;
    s.scene.planes = 60;
    s.scene.points_per_cluster = 16;
    s.pair_repeats = 5;
    s.scaling_points = {10, 100, 1000, 10000};
    s.scaling_max_per_point = 1000;
    s.scaling_keyframes = {10, 40, 160};
    s.scaling_planes = {10, 80, 640};
    s.scaling_max_pairs = 1e7;
    s.scaling_max_plane_points = 1e5;
  } else {
    const std::filesystem::path dir(o.sample_data);
    s.sample_config = (dir / "config.yaml").string();
    s.sample_ground_truth = (dir / "ground_truth.yaml").string();
    s.num_threads = 2;
    s.pair_repeats = 5;
    s.scaling_points = {10, 30, 100, 300, 1000, 3000, 10000};
    s.scaling_max_per_point = 10000;
  }
  return s;
}

nlohmann::json optionalNumber(double v) { return v < 0.0 ? nlohmann::json(nullptr) : number(v); }

nlohmann::json sizeScalingJson(const std::vector<bench::SizeScalingPoint>& pts) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& p : pts)
    a.push_back({{"keyframes", p.keyframes},
                 {"planes", p.planes},
                 {"features", p.features},
                 {"points", number(p.points)},
                 {"parameters", p.parameters},
                 {"rigcal_s", optionalNumber(p.rigcal_s)},
                 {"per_point_s", optionalNumber(p.per_point_s)},
                 {"4point_s", optionalNumber(p.four_point_s)},
                 {"plane_adjustment_s", optionalNumber(p.plane_adjustment_s)}});
  return a;
}

nlohmann::json toJson(const bench::SolverSuiteResult& r, bool quick) {
  nlohmann::json j;
  j["suite"] = "solver";
  j["quick"] = quick;
  j["scene"] = {{"name", r.scene_name},
                {"keyframes", r.scene.keyframes},
                {"lidars", r.scene.lidars},
                {"lidar_names", r.lidar_names},
                {"planes", r.scene.planes},
                {"features", r.features},
                {"points", number(r.points)},
                {"sum_sq_points", number(r.sum_sq_points)},
                {"points_per_cluster", r.scene.points_per_cluster},
                {"noise_m", r.scene.noise_m},
                {"parameters", r.parameters},
                {"start_max_error_deg", number(r.start_max_error_deg)},
                {"start_max_error_m", number(r.start_max_error_m)},
                {"build_s", number(r.scene_build_s)}};
  nlohmann::json methods = nlohmann::json::object();
  for (const auto& m : r.methods) {
    nlohmann::json e;
    e["iterations"] = m.lm.iterations;
    e["status"] = toString(m.lm.status);
    e["message"] = m.lm.message;
    e["points"] = number(m.points);
    e["mean_iteration_s"] = number(m.mean_iteration_s);
    e["total_s"] = number(m.total_s);
    e["total_cpu_s"] = number(m.total_cpu_s);
    e["cpu_per_iteration_s"] = number(m.cpu_per_iteration_s);
    e["initial_cost"] = number(m.lm.initial_cost);
    e["final_cost"] = number(m.lm.final_cost);
    e["max_error_deg"] = number(m.errors.max_deg);
    e["max_error_m"] = number(m.errors.max_m);
    e["error_deg"] = m.errors.deg;
    e["error_m"] = m.errors.m;
    methods[m.name] = e;
    j["max_error_deg_" + m.name] = number(m.errors.max_deg);
    j["max_error_m_" + m.name] = number(m.errors.max_m);
  }
  j["methods"] = methods;
  j["skipped"] = r.skipped;
  nlohmann::json pairs = nlohmann::json::object();
  for (const auto& p : r.pairs) {
    pairs[p.baseline] = {{"repeats", p.repeats},
                         {"rigcal_median_s", number(p.rigcal_median_s)},
                         {"baseline_median_s", number(p.baseline_median_s)},
                         {"speedup", number(p.speedup)}};
    j["speedup_vs_" + p.baseline] = number(p.speedup);
  }
  j["pairs"] = pairs;
  nlohmann::json scaling = nlohmann::json::array();
  for (const auto& s : r.scaling)
    scaling.push_back({{"points_per_feature", s.points_per_feature},
                       {"clusters", s.clusters},
                       {"rigcal_s", number(s.rigcal_s)},
                       {"per_point_s", optionalNumber(s.per_point_s)}});
  j["scaling"] = scaling;
  j["scaling_keyframes"] = sizeScalingJson(r.scaling_keyframes);
  j["scaling_features"] = sizeScalingJson(r.scaling_planes);
  j["total_s"] = number(r.total_s);
  return j;
}

std::string ms(double s) {
  if (s < 0.0) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", 1e3 * s);
  return buf;
}

void printSizeScaling(const char* title, const std::vector<bench::SizeScalingPoint>& pts) {
  std::printf("\n%s (one joint iteration, CPU [ms]; - = over the budget):\n", title);
  std::printf("  %9s %7s %8s %9s %6s %10s %12s %10s %12s\n", "keyframes", "planes", "features", "points",
              "params", "rigcal", "per_point", "4point", "plane_adj");
  for (const auto& p : pts)
    std::printf("  %9d %7d %8d %9.0f %6d %10s %12s %10s %12s\n", p.keyframes, p.planes, p.features, p.points,
                p.parameters, ms(p.rigcal_s).c_str(), ms(p.per_point_s).c_str(), ms(p.four_point_s).c_str(),
                ms(p.plane_adjustment_s).c_str());
}

void printTable(const bench::SolverSuiteResult& r) {
  std::printf("solver suite on the %s scene: %d keyframes, %d lidars, %d features, %.0f points, %d parameters\n",
              r.scene_name.c_str(), r.scene.keyframes, r.scene.lidars, r.features, r.points, r.parameters);
  std::printf("start: max extrinsic error %.3f deg, %.4f m\n", r.start_max_error_deg, r.start_max_error_m);
  std::printf("%-17s %6s %10s %16s %14s %14s %12s\n", "method", "iters", "points", "CPU/iter [ms]",
              "CPU total [s]", "max err [deg]", "max err [m]");
  for (const auto& m : r.methods)
    std::printf("%-17s %6d %10.0f %16.3f %14.3f %14.5f %12.6f\n", m.name.c_str(), m.lm.iterations, m.points,
                1e3 * m.cpu_per_iteration_s, m.total_cpu_s, m.errors.max_deg, m.errors.max_m);
  for (const auto& m : r.methods)
    if (!m.lm.converged()) std::printf("%s: %s %s\n", m.name.c_str(), toString(m.lm.status), m.lm.message.c_str());
  for (const auto& s : r.skipped) std::printf("skipped: %s\n", s.c_str());
  std::printf("\npair by pair (one joint iteration at the start, alternating, median CPU time):\n");
  for (const auto& p : r.pairs)
    std::printf("  rigcal %.3f ms vs %s %.3f ms over %d repeats: speedup %.1fx\n", 1e3 * p.rigcal_median_s,
                p.baseline.c_str(), 1e3 * p.baseline_median_s, p.repeats, p.speedup);
  std::printf("\nscaling (one plane feature, J and H, CPU): points  rigcal [us]  per-point [us]\n");
  for (const auto& s : r.scaling) {
    if (s.per_point_s >= 0.0)
      std::printf("  %8d %12.2f %14.1f\n", s.points_per_feature, 1e6 * s.rigcal_s, 1e6 * s.per_point_s);
    else
      std::printf("  %8d %12.2f %14s\n", s.points_per_feature, 1e6 * s.rigcal_s, "skipped");
  }
  printSizeScaling("scaling with keyframes", r.scaling_keyframes);
  printSizeScaling("scaling with features", r.scaling_planes);
  std::printf("\ntotal %.1f s (wall)\n", r.total_s);
}

int runBench(const BenchOptions& o) {
  if (o.suite == "association" || o.suite == "registration" || o.suite == "pipeline" || o.suite == "read") {
#ifdef RIGCAL_HAVE_BENCH_SUITES
    return runBenchSuite(o.suite, o.quick, o.json, o.real_sweep);
#else
    std::cerr << "rigcal bench: suite '" << o.suite << "' is not implemented yet (available: solver)\n";
    return kUsage;
#endif
  }
  if (o.suite != "solver") {
    std::cerr << "rigcal bench: unknown suite '" << o.suite
              << "' (available: solver, association, registration, pipeline, read)\n";
    return kUsage;
  }
  if (!o.quick && !std::filesystem::exists(std::filesystem::path(o.sample_data) / "config.yaml"))
    throw Error(ErrorKind::kUsage, o.sample_data,
                "no config.yaml here: run from the repository root or pass --sample-data DIR");
  const bench::SolverSuiteResult r = bench::runSolverSuite(solverSettings(o));
  if (o.json)
    std::cout << toJson(r, o.quick).dump(2) << "\n";
  else
    printTable(r);
  return kOk;
}

}  // namespace

Command registerBench(CLI::App& parent) {
  auto o = std::make_shared<BenchOptions>();
  CLI::App* app = parent.add_subcommand(
      "bench", "time rigcal against the approaches users would pick instead (docs/benchmarks.md)");
  app->add_option("--suite", o->suite,
                  "which suite to run: solver (rigcal vs per-point, 4-point, plane adjustment), association, "
                  "registration, pipeline, read (sweep directory vs bag read throughput)")
      ->capture_default_str();
  app->add_flag("--quick", o->quick, "smaller problem (solver: a synthetic rig), finishes within 45 s");
  app->add_option("--sample-data", o->sample_data,
                  "folder with config.yaml and ground_truth.yaml of the solver suite's scene")
      ->capture_default_str();
  app->add_option("--real-sweep", o->real_sweep,
                  "pipeline suite: a real sweep folder with config.yaml, calibrated from its start and from auto "
                  "(default: $RIGCAL_REAL_SWEEP, else ../shared/data/mlcc-scene2 beside the source tree; none: skip)");
  app->add_flag("--json", o->json, "print one JSON object instead of the tables");
  return Command{app, [o]() { return runBench(*o); }};
}

}  // namespace rigcal::app

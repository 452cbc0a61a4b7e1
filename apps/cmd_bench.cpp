// `rigcal bench --suite solver [--quick] [--json]`: rigcal's joint iteration against the
// per-point (BALM) and 4-point (mlcc-style) baselines on the same associations and start
// (docs/benchmarks.md "Solver"). Exit 0 ok, 1 usage (unknown suite).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "commands.h"
#include "pipeline/bench_baselines.h"

namespace rigcal::app {

namespace {

struct BenchOptions {
  std::string suite = "solver";
  bool quick = false;
  bool json = false;
};

nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

bench::SolverSuiteSettings solverSettings(bool quick) {
  bench::SolverSuiteSettings s;
  if (quick) {
    s.scene.keyframes = 8;
    s.scene.planes = 60;
    s.scene.points_per_cluster = 16;
    s.pair_repeats = 5;
    s.scaling_points = {10, 100, 1000, 10000};
    s.scaling_max_per_point = 1000;
  } else {
    s.scene.keyframes = 12;
    s.scene.planes = 100;
    s.scene.points_per_cluster = 20;
    s.pair_repeats = 5;
    s.scaling_points = {10, 30, 100, 300, 1000, 3000, 10000};
    s.scaling_max_per_point = 10000;
  }
  return s;
}

nlohmann::json toJson(const bench::SolverSuiteResult& r, bool quick) {
  nlohmann::json j;
  j["suite"] = "solver";
  j["quick"] = quick;
  j["scene"] = {{"keyframes", r.scene.keyframes},   {"lidars", r.scene.lidars},
                {"planes", r.scene.planes},         {"features", r.features},
                {"points_per_cluster", r.scene.points_per_cluster},
                {"noise_m", r.scene.noise_m},       {"parameters", r.parameters},
                {"start_ext_deg", r.scene.start_ext_deg}, {"start_ext_m", r.scene.start_ext_m}};
  nlohmann::json methods = nlohmann::json::object();
  for (const auto& m : r.methods) {
    nlohmann::json e;
    e["iterations"] = m.lm.iterations;
    e["status"] = toString(m.lm.status);
    e["points"] = number(m.points);
    e["mean_iteration_s"] = number(m.mean_iteration_s);
    e["total_s"] = number(m.total_s);
    e["total_cpu_s"] = number(m.total_cpu_s);
    e["cpu_per_iteration_s"] = number(m.cpu_per_iteration_s);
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
  nlohmann::json pairs = nlohmann::json::object();
  for (const auto& p : r.pairs) {
    pairs[p.baseline] = {{"repeats", p.repeats},
                         {"rigcal_median_s", number(p.rigcal_median_s)},
                         {"baseline_median_s", number(p.baseline_median_s)},
                         {"speedup", number(p.speedup)}};
    j[p.baseline == "4point" ? "speedup_vs_4point" : "speedup_vs_per_point"] = number(p.speedup);
  }
  j["pairs"] = pairs;
  nlohmann::json scaling = nlohmann::json::array();
  for (const auto& s : r.scaling)
    scaling.push_back({{"points_per_feature", s.points_per_feature},
                       {"clusters", s.clusters},
                       {"rigcal_s", number(s.rigcal_s)},
                       {"per_point_s", s.per_point_s < 0.0 ? nlohmann::json(nullptr) : number(s.per_point_s)}});
  j["scaling"] = scaling;
  j["total_s"] = number(r.total_s);
  return j;
}

void printTable(const bench::SolverSuiteResult& r) {
  std::printf("solver suite: %d keyframes, %d lidars, %d features, %d parameters\n", r.scene.keyframes,
              r.scene.lidars, r.features, r.parameters);
  std::printf("%-10s %6s %10s %16s %14s %14s %12s\n", "method", "iters", "points", "CPU/iter [ms]",
              "CPU total [s]", "max err [deg]", "max err [m]");
  for (const auto& m : r.methods)
    std::printf("%-10s %6d %10.0f %16.3f %14.3f %14.5f %12.6f\n", m.name.c_str(), m.lm.iterations, m.points,
                1e3 * m.cpu_per_iteration_s, m.total_cpu_s, m.errors.max_deg, m.errors.max_m);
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
  std::printf("\ntotal %.1f s (wall)\n", r.total_s);
}

int runBench(const BenchOptions& o) {
  if (o.suite != "solver") {
    std::cerr << "rigcal bench: suite '" << o.suite << "' is not implemented (available: solver)\n";
    return kUsage;
  }
  const bench::SolverSuiteResult r = bench::runSolverSuite(solverSettings(o.quick));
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
      "bench", "time rigcal's joint iteration against the per-point and 4-point baselines");
  app->add_option("--suite", o->suite, "which suite to run (solver)")->capture_default_str();
  app->add_flag("--quick", o->quick, "smaller problem, finishes within 45 s");
  app->add_flag("--json", o->json, "print one JSON object instead of the tables");
  return Command{app, [o]() { return runBench(*o); }};
}

}  // namespace rigcal::app

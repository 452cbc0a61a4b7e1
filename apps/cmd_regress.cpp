// `rigcal regress`: compares two results.yaml and says which lidars moved (docs/reliability.md).
// Exit 0 all within, 4 any lidar moved, 1 usage, 2 a results file unreadable or not comparable.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "commands.h"
#include "io/error.h"
#include "io/results_io.h"
#include "pipeline/regress.h"

namespace rigcal::app {

namespace {

struct RegressOptions {
  std::string baseline;
  std::string candidate;
  RegressSettings settings;
  bool json = false;
};

// A results folder stands for its results.yaml.
std::string resultsPath(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return (std::filesystem::path(path) / "results.yaml").string();
  return path;
}

nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json vector(const Eigen::VectorXd& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(number(v(i)));
  return a;
}

nlohmann::json toJson(const RegressReport& report, const std::string& baseline, const std::string& candidate) {
  nlohmann::json j;
  j["baseline"] = {{"path", baseline}, {"status", toString(report.baseline_status)}};
  j["candidate"] = {{"path", candidate}, {"status", toString(report.candidate_status)}};
  j["base_lidar"] = report.base_lidar;
  j["settings"] = {{"rot_tol_deg", report.settings.rot_tol_deg},
                   {"trans_tol_m", report.settings.trans_tol_m},
                   {"sigma_k", report.settings.sigma_k}};
  j["moved_count"] = report.moved_count;
  nlohmann::json moved = nlohmann::json::array();
  nlohmann::json lidars = nlohmann::json::array();
  for (const auto& r : report.lidars) {
    nlohmann::json l;
    l["name"] = r.name;
    l["presence"] = toString(r.presence);
    l["moved"] = r.moved;
    if (r.presence == LidarPresence::kBoth) {
      l["rotation_deg"] = number(r.rotation_deg);
      l["translation_m"] = number(r.translation_m);
      l["translation_delta_m"] = vector(r.translation_delta_m);
      l["d"] = vector(r.d);
      l["mahalanobis"] = number(r.mahalanobis);
      l["z"] = vector(r.z);
      l["exceeds"] = {{"rotation", r.exceeds_rotation},
                      {"translation", r.exceeds_translation},
                      {"sigma", r.exceeds_sigma}};
      l["significant_axes"] = r.significant_axes;
    }
    if (r.moved) moved.push_back(r.name);
    lidars.push_back(l);
  }
  j["moved"] = moved;
  j["lidars"] = lidars;
  return j;
}

int runRegress(const RegressOptions& o) {
  const std::string baseline_path = resultsPath(o.baseline);
  const std::string candidate_path = resultsPath(o.candidate);
  const std::string why = o.settings.validate();
  if (!why.empty()) {
    std::cerr << "rigcal regress: " << why << "\n";
    return kUsage;
  }
  CalibrationResult baseline, candidate;
  try {
    baseline = io::readResults(baseline_path);
    candidate = io::readResults(candidate_path);
  } catch (const Error& e) {
    std::cerr << "rigcal regress: " << e.what() << "\n";
    return e.kind() == ErrorKind::kUsage ? kUsage : kData;  // a bad results file is bad input data
  } catch (const std::exception& e) {
    std::cerr << "rigcal regress: " << e.what() << "\n";
    return kData;
  }
  const RegressReport report = compareResults(baseline, candidate, o.settings);
  if (!report.ok) {
    std::cerr << "rigcal regress: " << baseline_path << " vs " << candidate_path << ": " << report.error << "\n";
    return kData;
  }
  if (o.json)
    std::cout << toJson(report, baseline_path, candidate_path).dump(2) << "\n";
  else
    std::cout << regressTable(report, baseline_path, candidate_path);
  return report.anyMoved() ? kMoved : kOk;
}

}  // namespace

Command registerRegress(CLI::App& parent) {
  auto o = std::make_shared<RegressOptions>();
  CLI::App* app = parent.add_subcommand(
      "regress",
      "Has a lidar moved? Compares the extrinsics of two results.yaml (or results folders) lidar by\n"
      "lidar: d = boxminus(candidate, baseline), its rotation angle, the shift of the lidar origin,\n"
      "and the Mahalanobis distance sqrt(d^T (S_baseline + S_candidate)^-1 d). A lidar moved when any\n"
      "exceeds its limit; a lidar in only one file counts as moved.\n\n"
      "Exit codes: 0 all within, 1 usage error, 2 a results file unreadable or the two not\n"
      "            comparable (different base lidars), 4 at least one lidar moved.");
  app->add_option("--baseline", o->baseline, "the reference results.yaml (or its folder)")->required();
  app->add_option("--candidate", o->candidate, "the results.yaml (or folder) to check")->required();
  app->add_option("--rot-tol-deg", o->settings.rot_tol_deg, "rotation change counted as a move [deg]")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app->add_option("--trans-tol-m", o->settings.trans_tol_m, "lidar-origin shift counted as a move [m]")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app->add_option("--sigma", o->settings.sigma_k,
                  "combined sigmas (Mahalanobis distance) counted as a move; 0 = off [sigmas]")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app->add_flag("--json", o->json, "print the comparison as JSON instead of the table");
  return Command{app, [o]() { return runRegress(*o); }};
}

}  // namespace rigcal::app

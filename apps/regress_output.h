// Printing a regression (RegressReport of lib/pipeline/regress.h) for `rigcal regress` and
// `rigcal calibrate --baseline`: one place for the table / JSON and the exit code of a comparison.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <ostream>
#include <string>

#include "commands.h"
#include "rigcal/pipeline/regress.h"

namespace rigcal::app {

/// A results folder stands for its results.yaml.
inline std::string resultsPath(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return (std::filesystem::path(path) / "results.yaml").string();
  return path;
}

namespace regress_detail {
inline nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

inline nlohmann::json vector(const Eigen::VectorXd& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(number(v(i)));
  return a;
}
}  // namespace regress_detail

/// --rot-tol-deg, --trans-tol-m, --sigma bound to `settings` (regress and calibrate --baseline).
inline void addRegressOptions(CLI::App* app, RegressSettings* settings) {
  app->add_option("--rot-tol-deg", settings->rot_tol_deg, "rotation change counted as a move [deg]")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app->add_option("--trans-tol-m", settings->trans_tol_m, "lidar-origin shift counted as a move [m]")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app->add_option("--sigma", settings->sigma_k,
                  "combined sigmas (Mahalanobis distance) counted as a move; 0 = off [sigmas]")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
}

/// The JSON of a comparison (keys in docs/reliability.md "Output").
inline nlohmann::json regressJson(const RegressReport& report, const std::string& baseline,
                                  const std::string& candidate) {
  using regress_detail::number;
  using regress_detail::vector;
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
      nlohmann::json terms;
      for (int t = 0; t < 4; ++t) terms[kCovarianceTermNames[t]] = number(r.term_mahalanobis[t]);
      l["term_mahalanobis"] = terms;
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

/// Prints a comparison as the table (or JSON) on `out`, and returns its exit code: kMoved when a
/// lidar moved, else kOk. A report that is not ok (not comparable) prints the reason on `err` and
/// returns kData.
inline int printRegression(const RegressReport& report, const std::string& baseline_path,
                           const std::string& candidate_path, bool json, std::ostream& out, std::ostream& err,
                           const std::string& who) {
  if (!report.ok) {
    err << who << ": " << baseline_path << " vs " << candidate_path << ": " << report.error << "\n";
    return kData;
  }
  if (json)
    out << regressJson(report, baseline_path, candidate_path).dump(2) << "\n";
  else
    out << regressTable(report, baseline_path, candidate_path);
  return report.anyMoved() ? kMoved : kOk;
}

}  // namespace rigcal::app

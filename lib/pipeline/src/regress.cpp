#include "rigcal/pipeline/regress.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

namespace rigcal {

namespace {
constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool nonNegativeFinite(double v) { return std::isfinite(v) && v >= 0.0; }

// sqrt(d^T S^+ d) over the eigen-directions of S with eigenvalue above 1e-12 of the largest;
// NaN when S has no positive eigenvalue.
double mahalanobis(const Vec6& d, const Mat6& S) {
  const Eigen::SelfAdjointEigenSolver<Mat6> eig(0.5 * (S + S.transpose()));
  if (eig.info() != Eigen::Success) return kNaN;
  const Vec6& lambda = eig.eigenvalues();
  const double lambda_max = lambda.maxCoeff();
  if (!(lambda_max > 0.0)) return kNaN;
  const Vec6 q = eig.eigenvectors().transpose() * d;
  double m2 = 0.0;
  for (int i = 0; i < 6; ++i)
    if (lambda(i) > 1e-12 * lambda_max) m2 += q(i) * q(i) / lambda(i);
  return std::sqrt(m2);
}

// The index of a lidar name, or the name of a duplicate.
bool indexNames(const std::vector<LidarResult>& lidars, std::map<std::string, std::size_t>* index,
                std::string* duplicate) {
  for (std::size_t i = 0; i < lidars.size(); ++i)
    if (!index->emplace(lidars[i].name, i).second) {
      *duplicate = lidars[i].name;
      return false;
    }
  return true;
}
}  // namespace

bool RegressSettings::isValid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!nonNegativeFinite(rot_tol_deg)) return fail("rot_tol_deg must be a finite number >= 0 [deg]");
  if (!nonNegativeFinite(trans_tol_m)) return fail("trans_tol_m must be a finite number >= 0 [m]");
  if (!nonNegativeFinite(sigma_k)) return fail("sigma_k must be a finite number >= 0 (0 = off) [sigmas]");
  return true;
}

LidarRegression compareLidar(const LidarResult& baseline, const LidarResult& candidate,
                             const RegressSettings& settings) {
  LidarRegression r;
  r.name = candidate.name;
  r.presence = LidarPresence::kBoth;
  const SE3& T_b = baseline.T_base_lidar;
  const SE3& T_c = candidate.T_base_lidar;
  // T_c = T_b [+] d (DESIGN.md [+], BALM2 eq. 27).
  r.d = boxminus(T_c, T_b);
  r.rotation_deg = r.d.head<3>().norm() * kRadToDeg;
  r.translation_delta_m = T_c.translation() - T_b.translation();
  r.translation_m = r.translation_delta_m.norm();

  // Both covariances are of the left [+] tangent at their own estimate in the base frame; for the
  // small d compared here the tangents coincide to first order. The runs are independent but for
  // the sensors' intrinsic errors, common to both and cancelling in d: the consider terms are left out.
  const Mat6 S = baseline.covariance - baseline.covariance_consider + candidate.covariance - candidate.covariance_consider;
  r.mahalanobis = mahalanobis(r.d, S);
  const Mat6 terms[4][2] = {{baseline.covariance_point_noise, candidate.covariance_point_noise},
                            {baseline.covariance_jackknife, candidate.covariance_jackknife},
                            {baseline.covariance_association, candidate.covariance_association},
                            {baseline.covariance_consider, candidate.covariance_consider}};
  for (int t = 0; t < 4; ++t) r.term_mahalanobis[t] = mahalanobis(r.d, terms[t][0] + terms[t][1]);
  r.has_covariance = !std::isnan(r.mahalanobis);
  for (int i = 0; i < 6; ++i) r.z(i) = S(i, i) > 0.0 ? r.d(i) / std::sqrt(S(i, i)) : kNaN;

  r.exceeds_rotation = r.rotation_deg > settings.rot_tol_deg;
  r.exceeds_translation = r.translation_m > settings.trans_tol_m;
  if (settings.sigma_k > 0.0) {
    r.exceeds_sigma = r.has_covariance && r.mahalanobis > settings.sigma_k;
    for (int i = 0; i < 6; ++i)
      if (std::abs(r.z(i)) > settings.sigma_k) r.significant_axes.push_back(kTangentAxisNames[i]);
  }
  r.moved = r.exceeds_rotation || r.exceeds_translation || r.exceeds_sigma;
  return r;
}

RegressReport compareResults(const CalibrationResult& baseline, const CalibrationResult& candidate,
                             const RegressSettings& settings) {
  RegressReport report;
  report.settings = settings;
  report.base_lidar = baseline.base_lidar;
  report.baseline_status = baseline.status;
  report.candidate_status = candidate.status;
  if (std::string why; !settings.isValid(&why)) {
    report.ok = false;
    report.error = why;
    return report;
  }
  if (baseline.base_lidar != candidate.base_lidar) {
    report.ok = false;
    report.error = "base_lidar differs (baseline '" + baseline.base_lidar + "', candidate '" +
                   candidate.base_lidar + "'): the extrinsics are in different frames";
    return report;
  }
  std::map<std::string, std::size_t> in_baseline, in_candidate;
  std::string duplicate;
  if (!indexNames(baseline.lidars, &in_baseline, &duplicate) ||
      !indexNames(candidate.lidars, &in_candidate, &duplicate)) {
    report.ok = false;
    report.error = "lidar '" + duplicate + "' appears twice in one result";
    return report;
  }

  for (const LidarResult& b : baseline.lidars) {
    const auto c = in_candidate.find(b.name);
    if (c == in_candidate.end()) {
      LidarRegression r;
      r.name = b.name;
      r.presence = LidarPresence::kBaselineOnly;
      r.moved = true;
      report.lidars.push_back(r);
    } else {
      report.lidars.push_back(compareLidar(b, candidate.lidars[c->second], settings));
    }
  }
  for (const LidarResult& c : candidate.lidars) {
    if (in_baseline.count(c.name)) continue;
    LidarRegression r;
    r.name = c.name;
    r.presence = LidarPresence::kCandidateOnly;
    r.moved = true;
    report.lidars.push_back(r);
  }
  for (const auto& r : report.lidars) report.moved_count += r.moved ? 1 : 0;
  return report;
}

namespace {
std::string format(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

std::string padRight(const std::string& s, std::size_t width) {
  return s.size() >= width ? s : s + std::string(width - s.size(), ' ');
}

std::string padLeft(const std::string& s, std::size_t width) {
  return s.size() >= width ? s : std::string(width - s.size(), ' ') + s;
}

std::string verdict(const LidarRegression& r) {
  if (r.presence == LidarPresence::kBaselineOnly) return "MOVED (only in the baseline)";
  if (r.presence == LidarPresence::kCandidateOnly) return "MOVED (only in the candidate)";
  if (!r.moved) return "within";
  std::string why;
  auto add = [&](const std::string& s) { why += (why.empty() ? "" : ", ") + s; };
  if (r.exceeds_rotation) add("rotation");
  if (r.exceeds_translation) add("translation");
  if (r.exceeds_sigma) {
    std::string axes;
    for (const auto& a : r.significant_axes) axes += (axes.empty() ? "" : " ") + a;
    add(axes.empty() ? "sigma" : "sigma: " + axes);
  }
  return "MOVED (" + why + ")";
}
}  // namespace

std::string regressTable(const RegressReport& report, const std::string& baseline_name,
                         const std::string& candidate_name) {
  std::string out;
  out += "baseline:  " + baseline_name + " (" + toString(report.baseline_status) + ")\n";
  out += "candidate: " + candidate_name + " (" + toString(report.candidate_status) + ")\n";
  if (!report.ok) return out + "cannot compare: " + report.error + "\n";
  const RegressSettings& s = report.settings;
  out += "base lidar " + report.base_lidar + "; moved when rotation > " + format("%g", s.rot_tol_deg) +
         " deg, or translation > " + format("%g", 1e3 * s.trans_tol_m) + " mm" +
         (s.sigma_k > 0.0 ? ", or Mahalanobis distance > " + format("%g", s.sigma_k) + " combined sigmas"
                          : std::string(" (sigma test off)")) +
         "\n\n";
  std::size_t name_width = 5;
  for (const auto& r : report.lidars) name_width = std::max(name_width, r.name.size());
  out += padRight("lidar", name_width) + "  rotation [deg]  translation [mm]  sigmas  verdict\n";
  std::string moved;
  for (const auto& r : report.lidars) {
    std::string row = padRight(r.name, name_width) + "  ";
    if (r.presence == LidarPresence::kBoth) {
      row += padLeft(format("%.4f", r.rotation_deg), 14) + "  " + padLeft(format("%.2f", 1e3 * r.translation_m), 16) +
             "  " + padLeft(r.has_covariance ? format("%.1f", r.mahalanobis) : "n/a", 6);
    } else {
      row += padLeft("-", 14) + "  " + padLeft("-", 16) + "  " + padLeft("-", 6);
    }
    out += row + "  " + verdict(r) + "\n";
    if (r.moved) moved += (moved.empty() ? "" : ", ") + r.name;
  }
  out += "\n";
  if (report.moved_count == 0)
    out += "all " + std::to_string(report.lidars.size()) + " lidars within\n";
  else
    out += std::to_string(report.moved_count) + " of " + std::to_string(report.lidars.size()) +
           " lidars moved: " + moved + "\n";
  return out;
}

}  // namespace rigcal

// `rigcal regress`: has a lidar moved between two calibrations of the same rig?
// (docs/reliability.md "`rigcal regress`"). Core types only: two CalibrationResult in, a verdict per lidar
// out; no files, no printing.
//
// Per lidar present in both results, with T_b = baseline T_base_lidar and T_c = candidate:
//   d = boxminus(T_c, T_b), i.e. T_c = T_b [+] d (DESIGN.md [+], BALM2 eq. 27), d = [rx ry rz tx ty tz];
//   rotation angle  = |Log(R_c R_b^T)|                        [deg]
//   translation     = |t_c - t_b| (the lidar origin's shift in the base frame)  [m]
//   S               = (S_b - C_b) + (S_c - C_c), S the reported covariance and C its consider term
//                     (both of the same left [+] tangent in the base frame; the two calibrations are
//                     independent apart from the sensors' common intrinsic errors, which the consider
//                     term C models and which move both results alike, so they cancel in d; a result
//                     without the terms has C = 0)
//   mahalanobis     = sqrt(d^T S^+ d)  (S^+ the pseudo-inverse over the eigenvalues of S above
//                     1e-12 of the largest; NaN when S is zero, i.e. no covariance in either file)
//   z_i             = d_i / sqrt(S_ii)  per axis (NaN where S_ii is zero); |z_i| <= mahalanobis.
// A lidar has moved when angle > rot_tol_deg, or translation > trans_tol_m, or (sigma_k > 0 and)
// mahalanobis > sigma_k. A lidar in only one of the two results counts as moved (the rig changed).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "rigcal/core/calibration_result.h"
#include "rigcal/core/se3.h"

namespace rigcal {

struct RegressSettings {
  double rot_tol_deg = 0.1;    ///< a rotation change above this is a move [deg]
  double trans_tol_m = 0.005;  ///< a lidar-origin shift above this is a move [m]
  /// A change more than this many combined sigmas (Mahalanobis distance of d under S_b + S_c) is a
  /// move; 0 switches the statistical test off [sigmas]. 5 sigmas in 6 dof: a false alarm rate of
  /// 3e-4 per lidar when the covariances are right.
  double sigma_k = 5.0;

  /// True when valid; else false with what is wrong (negative or non-finite tolerance) in *why.
  bool isValid(std::string* why = nullptr) const;
};

enum class LidarPresence { kBoth, kBaselineOnly, kCandidateOnly };

inline const char* toString(LidarPresence p) {
  switch (p) {
    case LidarPresence::kBoth: return "both";
    case LidarPresence::kBaselineOnly: return "baseline_only";
    case LidarPresence::kCandidateOnly: return "candidate_only";
  }
  return "unknown";
}

struct LidarRegression {
  std::string name;
  LidarPresence presence = LidarPresence::kBoth;
  /// The fields below are meaningful for presence == kBoth.
  Vec6 d = Vec6::Zero();                ///< boxminus(T_c, T_b) [rad, m]
  double rotation_deg = 0.0;            ///< |Log(R_c R_b^T)| [deg]
  double translation_m = 0.0;           ///< |t_c - t_b| [m]
  Vec3 translation_delta_m = Vec3::Zero();  ///< t_c - t_b [m]
  double mahalanobis = 0.0;             ///< sqrt(d^T S^+ d), S as above [sigmas]; NaN: no covariance
  /// sqrt(d^T T^+ d) under each covariance term T_b + T_c alone, in the order of kCovarianceTermNames
  /// (point noise, jackknife, association, consider) [sigmas]; NaN where both results lack the term.
  std::array<double, 4> term_mahalanobis{};
  Vec6 z = Vec6::Zero();                ///< d_i / sqrt(S_ii) [sigmas]; NaN where S_ii = 0
  bool has_covariance = false;          ///< S_b + S_c is not zero
  bool exceeds_rotation = false;        ///< rotation_deg > rot_tol_deg
  bool exceeds_translation = false;     ///< translation_m > trans_tol_m
  bool exceeds_sigma = false;           ///< sigma test on and mahalanobis > sigma_k
  /// Axes of d with |z_i| > sigma_k, named "rx" "ry" "rz" "tx" "ty" "tz" (empty with the test off).
  std::vector<std::string> significant_axes;
  bool moved = false;                   ///< any exceeds_*, or present in one result only
};

struct RegressReport {
  bool ok = true;                ///< false: the results cannot be compared (see error)
  std::string error;             ///< why not, e.g. different base lidars
  RegressSettings settings;      ///< as used
  std::string base_lidar;
  CalibrationStatus baseline_status = CalibrationStatus::kOk;
  CalibrationStatus candidate_status = CalibrationStatus::kOk;
  /// Baseline order first, then the lidars only in the candidate (candidate order).
  std::vector<LidarRegression> lidars;
  int moved_count = 0;

  bool anyMoved() const { return moved_count > 0; }
};

/// The covariance terms of a LidarResult (docs/algorithms.md "Reported covariance"), as named in
/// results.yaml's covariance_terms.
inline constexpr const char* kCovarianceTermNames[4] = {"point_noise", "jackknife", "association", "consider"};

/// The tangent axis names of d, in order.
inline constexpr const char* kTangentAxisNames[6] = {"rx", "ry", "rz", "tx", "ty", "tz"};

/// Compares one lidar's extrinsic (both present).
LidarRegression compareLidar(const LidarResult& baseline, const LidarResult& candidate,
                             const RegressSettings& settings);

/// Compares every lidar of the two results. Not ok (and no lidars) when the settings are invalid,
/// the base lidars differ (the extrinsics would be in different frames) or a result has a lidar
/// twice.
RegressReport compareResults(const CalibrationResult& baseline, const CalibrationResult& candidate,
                             const RegressSettings& settings = {});

/// The human-readable table of a report: one row per lidar (rotation [deg], translation [mm],
/// Mahalanobis [sigmas], verdict with the exceeded criteria), then a summary line naming the moved
/// lidars. `baseline_name` / `candidate_name` label the two results in the heading.
std::string regressTable(const RegressReport& report, const std::string& baseline_name,
                         const std::string& candidate_name);

}  // namespace rigcal

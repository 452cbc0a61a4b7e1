#include "rigcal/pipeline/scan_to_map_odometry.h"

#include <algorithm>
#include <cmath>

#include "rigcal/pipeline/icp.h"

namespace rigcal {

namespace {

constexpr double kDeg = M_PI / 180.0;
/// Two step results whose inlier shares differ by less than this are equal; the lower rmse wins [-].
constexpr double kShareMargin = 0.02;
/// A guess with a consistent angle registering at least this share of the scan is accepted
/// without trying the first_step_candidates (the prediction worked) [-].
constexpr double kPredictionShare = 0.5;
/// The candidates' short ICP runs on voxels of at least this size [m].
constexpr double kCandidateVoxelM = 0.3;
/// Progress is logged every this many scans [scans]; characters of the share / rmse in messages.
constexpr std::size_t kLogEveryScans = 8;
constexpr std::size_t kShareDigits = 4;
constexpr std::size_t kAngleChars = 5;
constexpr std::size_t kRmseDigits = 5;

Eigen::Matrix3Xf transformed(const SE3& T, const Eigen::Matrix3Xf& p) { return T.cast<float>() * p; }

Eigen::Matrix3Xf concat(const Eigen::Matrix3Xf& a, const Eigen::Matrix3Xf& b) {
  Eigen::Matrix3Xf m(3, a.cols() + b.cols());
  m << a, b;
  return m;
}

bool usable(const IcpResult& r) {
  return r.status == IcpStatus::kConverged || r.status == IcpStatus::kMaxIterations;
}

double seconds(std::int64_t a_ns, std::int64_t b_ns) { return 1e-9 * static_cast<double>(b_ns - a_ns); }

/// True when the scan carries per-point times that differ (a scan taken while moving).
bool timed(const Scan& scan) {
  if (!scan.hasTime() || scan.time_s.size() != scan.size()) return false;
  const auto [lo, hi] = std::minmax_element(scan.time_s.begin(), scan.time_s.end());
  return *hi > *lo;
}

/// The points of a timed scan in its frame at its stamp, under the constant body-frame motion
/// D_per_s (the last registered step, D over dt_s seconds): p = interpolate(I, D, time / dt) p_tau.
Eigen::Matrix3Xf compensated(const Scan& scan, const SE3& D, double dt_s) {
  Eigen::Matrix3Xf out(3, scan.points.cols());
  float last_time = std::nanf("");
  Eigen::Isometry3f T = Eigen::Isometry3f::Identity();
  for (Eigen::Index c = 0; c < scan.points.cols(); ++c) {
    const float t = scan.time_s[static_cast<std::size_t>(c)];
    if (!(t == last_time)) {
      last_time = t;
      T = interpolate(SE3::Identity(), D, static_cast<double>(t) / dt_s).cast<float>();
    }
    out.col(c) = T * scan.points.col(c);
  }
  return out;
}

}  // namespace

OdometryResult scanToMapOdometry(const std::vector<Scan>& scans, const OdometrySettings& s, const LogFn& log,
                                 const std::string& label, const std::vector<Vec3>& expected_step_axis) {
  OdometryResult out;
  if (scans.empty()) {
    out.message = "no scans";
    return out;
  }
  out.T_0_i = {SE3::Identity()};
  out.scan_index = {0};
  out.rmse_m = {0.0};
  out.inlier_share = {1.0};
  Eigen::Matrix3Xf map = voxelDownsample(scans[0].points, s.map_voxel_m);
  IcpSettings fine = s.icp;
  fine.source_voxel_m = 0.0;  // each scan is downsampled once below
  const double stride_angle_rad = s.stride_angle_deg * kDeg;
  // The accepted steps the axis check compares with: (base axis, lidar axis).
  std::vector<std::pair<Vec3, Vec3>> axes;
  std::size_t i = 1;
  while (i < scans.size()) {
    const std::size_t m = out.T_0_i.size();  // registered scans so far
    const std::size_t prev = out.scan_index.back();
    const bool strided = i > prev + 1;
    const IcpTarget target(map, true, s.icp.normal_neighbors);
    // The last registered step D (over dt seconds), for the prediction and the motion compensation.
    const bool have_step = m >= 2;
    const SE3 D = have_step ? out.T_0_i[m - 2].inverse() * out.T_0_i[m - 1] : SE3::Identity();
    const double dt_step = have_step ? seconds(scans[out.scan_index[m - 2]].stamp_ns, scans[prev].stamp_ns) : 0.0;
    const Eigen::Matrix3Xf points =
        have_step && dt_step > 0.0 && timed(scans[i]) ? compensated(scans[i], D, dt_step) : scans[i].points;
    const Eigen::Matrix3Xf source = voxelDownsample(points, s.icp.source_voxel_m);
    const std::size_t n_src = std::max<std::size_t>(1, static_cast<std::size_t>(source.cols()));
    const bool check_angle = i < s.expected_step_angle_rad.size();
    const SE3& T_prev = out.T_0_i[m - 1];
    const bool check_axis = check_angle && i < expected_step_axis.size() && prev + 1 == i &&
                            expected_step_axis[i].squaredNorm() > 0.5 &&
                            s.expected_step_angle_rad[i] >= kAxisCheckMinStepDeg * kDeg;
    // The rotation of the step from the previous pose to T.
    auto stepOf = [&](const SE3& T) { return Eigen::AngleAxisd((T_prev.inverse() * T).linear()); };
    // Whether a step about axis b makes the base's axis angle with every earlier step's.
    auto axisOk = [&](const Vec3& b) {
      if (!check_axis) return true;
      for (const auto& [base_axis, lidar_axis] : axes) {
        const double base = std::acos(std::clamp(expected_step_axis[i].dot(base_axis), -1.0, 1.0));
        const double lidar = std::acos(std::clamp(b.dot(lidar_axis), -1.0, 1.0));
        if (std::abs(base - lidar) > kAxisToleranceDeg * kDeg) return false;
      }
      return true;
    };
    // T's step turns by the base's angle (and, where checked, about a consistent axis).
    auto angleOk = [&](const SE3& T) {
      if (!check_angle) return true;
      const Eigen::AngleAxisd step = stepOf(T);
      return std::abs(step.angle() - s.expected_step_angle_rad[i]) <= s.step_angle_tolerance_deg * kDeg &&
             axisOk(step.axis());
    };
    std::vector<SE3> guesses;
    if (!have_step) {
      guesses.push_back(SE3::Identity());
    } else {
      // Constant-velocity prediction: the last step repeated (scaled to this step's time where the
      // scans are strided; turntables and loops move evenly); the previous pose as the fallback
      // (stop-and-go with an irregular stop).
      const bool prev_strided = prev > out.scan_index[m - 2] + 1;
      const double ratio = (strided || prev_strided) && dt_step > 0.0
                               ? seconds(scans[prev].stamp_ns, scans[i].stamp_ns) / dt_step
                               : 1.0;
      guesses.push_back(T_prev * (ratio == 1.0 ? D : interpolate(SE3::Identity(), D, ratio)));
      guesses.push_back(T_prev);
    }
    IcpResult best;
    double best_share = -1.0;
    bool best_angle_ok = false;
    std::string last_failure;
    auto tryGuesses = [&](const std::vector<SE3>& list, bool stop_early) {
      for (std::size_t g = 0; g < list.size(); ++g) {
        const IcpResult r = icp(source, target, list[g], fine);
        if (!usable(r)) {
          last_failure = std::string(toString(r.status)) + ": " + r.message;
          continue;
        }
        const double share = static_cast<double>(r.inliers) / static_cast<double>(n_src);
        const bool angle_ok = angleOk(r.T_target_source);
        // A consistent angle first; then a clearly larger inlier share; within kShareMargin the
        // lower rmse.
        const bool better = best_share < 0.0 || (angle_ok && !best_angle_ok) ||
                            (angle_ok == best_angle_ok &&
                             (share > best_share + kShareMargin || (share > best_share - kShareMargin && r.rmse_m < best.rmse_m)));
        if (better) {
          best = r;
          best_share = share;
          best_angle_ok = angle_ok;
        }
        if (stop_early && angle_ok && share >= kPredictionShare) return;  // the prediction worked
      }
    };
    tryGuesses(guesses, have_step);
    const bool prediction_failed = !best_angle_ok || best_share < kPredictionShare;
    if (prediction_failed && strided) {
      // Early slip detection: a strided step the prediction does not explain is retried on the
      // scan right after the last registered one (the cheap fallback) before any search.
      i = prev + 1;
      continue;
    }
    if (prediction_failed) {
      // The candidates (with this step's expected angle where one is known), first each a short
      // coarse ICP (kCandidateVoxelM voxels at least); the few best by (consistent angle, inlier share) then the full one.
      struct Quick {
        SE3 start;
        bool angle_ok;
        double share;
      };
      std::vector<Quick> quick;
      IcpSettings coarse = s.icp;
      coarse.source_voxel_m = 0.0;
      coarse.max_iterations = s.candidate_iterations;
      const Eigen::Matrix3Xf coarse_source = voxelDownsample(points, std::max(kCandidateVoxelM, s.icp.source_voxel_m));
      const double n_coarse = static_cast<double>(std::max<Eigen::Index>(1, coarse_source.cols()));
      for (const auto& c : s.first_step_candidates) {
        const Eigen::AngleAxisd aa(c.linear());
        const SE3 step = check_angle ? makeSE3(expSO3(aa.axis() * s.expected_step_angle_rad[i]), c.translation()) : c;
        const SE3 start = T_prev * step;
        const IcpResult r = icp(coarse_source, target, start, coarse);
        if (!usable(r)) continue;
        quick.push_back({start, angleOk(r.T_target_source), static_cast<double>(r.inliers) / n_coarse});
      }
      std::stable_sort(quick.begin(), quick.end(), [](const Quick& a, const Quick& b) {
        return a.angle_ok != b.angle_ok ? a.angle_ok : a.share > b.share;
      });
      std::vector<SE3> more;
      for (std::size_t q = 0; q < quick.size() && static_cast<int>(q) < s.candidates_refined; ++q)
        more.push_back(quick[q].start);
      tryGuesses(more, false);
    }
    if (check_angle && best_share >= 0.0 && !best_angle_ok) {
      // A X = X B: the lidar turns by the base's angle at every step. No guess does here, so the
      // odometry slipped (a wrong ICP minimum, or too little overlap); every later step would be
      // registered to a map that carries the slip, so the run ends here.
      const Eigen::AngleAxisd step = stepOf(best.T_target_source);
      out.failed_scan = static_cast<int>(i);
      out.slipped = true;
      out.message = label + ": scan " + std::to_string(i) + " slipped (the best registration turns by " +
                    std::to_string(step.angle() / kDeg).substr(0, kAngleChars) + " deg, the base by " +
                    std::to_string(s.expected_step_angle_rad[i] / kDeg).substr(0, kAngleChars) + " deg";
      if (!axisOk(step.axis()))
        out.message += ", about an axis inconsistent with an earlier step's: the axis angle differs from the base's by more than " +
                       std::to_string(kAxisToleranceDeg).substr(0, kAngleChars - 1) + " deg";
      out.message += ")";
      return out;
    }
    if (best_share < 0.0 || best_share < s.min_inlier_share) {
      out.failed_scan = static_cast<int>(i);
      out.message = label + ": ICP of scan " + std::to_string(i) + " to the map failed (" +
                    (best_share < 0.0 ? last_failure
                                      : "inlier share " + std::to_string(best_share).substr(0, kShareDigits)) +
                    ")";
      return out;
    }
    if (check_axis)
      axes.emplace_back(expected_step_axis[i], stepOf(best.T_target_source).axis());
    out.T_0_i.push_back(best.T_target_source);
    out.scan_index.push_back(i);
    out.rmse_m.push_back(best.rmse_m);
    out.inlier_share.push_back(best_share);
    map = voxelDownsample(concat(map, transformed(best.T_target_source, points)), s.map_voxel_m);
    if (log && ((out.T_0_i.size() - 1) % kLogEveryScans == 0 || i + 1 == scans.size()))
      log(label + ": " + std::to_string(i + 1) + "/" + std::to_string(scans.size()) + " scans" +
          (out.T_0_i.size() == i + 1 ? std::string(" registered")
                                     : " done, " + std::to_string(out.T_0_i.size()) + " registered") +
          " (rmse " + std::to_string(best.rmse_m * 1000.0).substr(0, kRmseDigits) + " mm)");
    // The next scan: one step on, or (keyframe-only) the furthest within max_stride whose
    // predicted motion from this one stays within the stride angle and distance.
    std::size_t next = i + 1;
    if (s.max_stride > 1 && next < scans.size()) {
      const SE3 step = out.T_0_i[m - 1].inverse() * best.T_target_source;
      const double dt = seconds(scans[prev].stamp_ns, scans[i].stamp_ns);
      const double angle_rate = dt > 0.0 ? Eigen::AngleAxisd(step.linear()).angle() / dt : 0.0;
      const double speed = dt > 0.0 ? step.translation().norm() / dt : 0.0;
      const std::size_t last = std::min(scans.size() - 1, i + static_cast<std::size_t>(s.max_stride));
      while (next < last) {
        const double ahead = seconds(scans[i].stamp_ns, scans[next + 1].stamp_ns);
        if (angle_rate * ahead > stride_angle_rad || speed * ahead > s.stride_distance_m) break;
        ++next;
      }
    }
    i = next;
  }
  out.ok = true;
  return out;
}

}  // namespace rigcal

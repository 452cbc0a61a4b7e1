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

}  // namespace

OdometryResult scanToMapOdometry(const std::vector<Scan>& scans, const OdometrySettings& s, const LogFn& log,
                                 const std::string& label) {
  OdometryResult out;
  if (scans.empty()) {
    out.message = "no scans";
    return out;
  }
  out.T_0_i = {SE3::Identity()};
  out.rmse_m = {0.0};
  out.inlier_share = {1.0};
  Eigen::Matrix3Xf map = voxelDownsample(scans[0].points, s.map_voxel_m);
  for (std::size_t i = 1; i < scans.size(); ++i) {
    const IcpTarget target(map, true, s.icp.normal_neighbors);
    const std::size_t n_src =
        std::max<std::size_t>(1, static_cast<std::size_t>(s.icp.source_voxel_m > 0.0
                                                              ? voxelDownsample(scans[i].points, s.icp.source_voxel_m).cols()
                                                              : scans[i].points.cols()));
    const bool check_angle = i < s.expected_step_angle_rad.size();
    auto angleOk = [&](const SE3& T) {
      if (!check_angle) return true;
      const double a = Eigen::AngleAxisd((out.T_0_i[i - 1].inverse() * T).linear()).angle();
      return std::abs(a - s.expected_step_angle_rad[i]) <= s.step_angle_tolerance_deg * kDeg;
    };
    std::vector<SE3> guesses;
    if (i == 1) {
      guesses.push_back(SE3::Identity());
    } else {
      // Constant-velocity prediction: the last step repeated (turntables and loops move evenly);
      // the previous pose as the fallback (stop-and-go with an irregular stop).
      guesses.push_back(out.T_0_i[i - 1] * (out.T_0_i[i - 2].inverse() * out.T_0_i[i - 1]));
      guesses.push_back(out.T_0_i[i - 1]);
    }
    IcpResult best;
    double best_share = -1.0;
    bool best_angle_ok = false;
    std::string last_failure;
    auto tryGuesses = [&](const std::vector<SE3>& list, bool stop_early) {
      for (std::size_t g = 0; g < list.size(); ++g) {
        const IcpResult r = icp(scans[i].points, target, list[g], s.icp);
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
    tryGuesses(guesses, i >= 2);
    if (!best_angle_ok || best_share < kPredictionShare) {
      // The candidates (with this step's expected angle where one is known), first each a short
      // coarse ICP (kCandidateVoxelM voxels at least); the few best by (consistent angle, inlier share) then the full one.
      struct Quick {
        SE3 start;
        bool angle_ok;
        double share;
      };
      std::vector<Quick> quick;
      IcpSettings coarse = s.icp;
      coarse.source_voxel_m = std::max(kCandidateVoxelM, s.icp.source_voxel_m);
      coarse.max_iterations = s.candidate_iterations;
      const double n_coarse =
          static_cast<double>(std::max<Eigen::Index>(1, voxelDownsample(scans[i].points, coarse.source_voxel_m).cols()));
      for (const auto& c : s.first_step_candidates) {
        const Eigen::AngleAxisd aa(c.linear());
        const SE3 step = check_angle ? makeSE3(expSO3(aa.axis() * s.expected_step_angle_rad[i]), c.translation()) : c;
        const SE3 start = out.T_0_i[i - 1] * step;
        const IcpResult r = icp(scans[i].points, target, start, coarse);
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
    if (best_share < 0.0 || best_share < s.min_inlier_share) {
      out.failed_scan = static_cast<int>(i);
      out.message = label + ": ICP of scan " + std::to_string(i) + " to the map failed (" +
                    (best_share < 0.0 ? last_failure
                                      : "inlier share " + std::to_string(best_share).substr(0, kShareDigits)) +
                    ")";
      return out;
    }
    out.T_0_i.push_back(best.T_target_source);
    out.rmse_m.push_back(best.rmse_m);
    out.inlier_share.push_back(best_share);
    map = voxelDownsample(concat(map, transformed(best.T_target_source, scans[i].points)), s.map_voxel_m);
    if (log && (i % kLogEveryScans == 0 || i + 1 == scans.size()))
      log(label + ": " + std::to_string(i + 1) + "/" + std::to_string(scans.size()) +
          " scans registered (rmse " + std::to_string(best.rmse_m * 1000.0).substr(0, kRmseDigits) + " mm)");
  }
  out.ok = true;
  return out;
}

}  // namespace rigcal

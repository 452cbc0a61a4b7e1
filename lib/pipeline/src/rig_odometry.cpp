#include "rigcal/pipeline/rig_odometry.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "rigcal/core/pose_track.h"

namespace rigcal {

namespace {
constexpr double kDeg = M_PI / 180.0;

std::int64_t absDiff(std::int64_t a, std::int64_t b) { return a > b ? a - b : b - a; }

std::string percent(double share) { return std::to_string(static_cast<int>(std::lround(share * 100.0))) + " %"; }
}  // namespace

std::vector<Scan> mergeRigScans(const RigScans& rig, const RigOdometrySettings& s) {
  std::vector<Scan> merged;
  if (rig.scan_sets.empty()) return merged;
  const std::vector<Scan>& base = rig.scan_sets[0];
  // Pair window: at most max_pair_dt_s and half the smallest base spacing, so a scan joins the
  // base scan of its own stop (stop-and-go) or its own moment (continuous).
  std::int64_t max_dt = static_cast<std::int64_t>(std::llround(s.max_pair_dt_s * 1e9));
  for (std::size_t i = 1; i < base.size(); ++i)
    max_dt = std::min(max_dt, absDiff(base[i].stamp_ns, base[i - 1].stamp_ns) / 2);
  for (const Scan& b : base) {
    std::vector<Eigen::Matrix3Xf> parts = {b.points};
    Eigen::Index n = b.points.cols();
    for (std::size_t k = 1; k < rig.scan_sets.size() && k < rig.T_B_L.size(); ++k) {
      const Scan* nearest = nullptr;
      std::int64_t best = std::numeric_limits<std::int64_t>::max();
      for (const Scan& c : rig.scan_sets[k]) {
        const std::int64_t dt = absDiff(c.stamp_ns, b.stamp_ns);
        if (dt <= max_dt && dt < best) {
          best = dt;
          nearest = &c;
        }
      }
      if (!nearest) continue;
      parts.push_back(rig.T_B_L[k].cast<float>() * nearest->points);
      n += parts.back().cols();
    }
    Scan m;
    m.stamp_ns = b.stamp_ns;
    m.points.resize(3, n);
    Eigen::Index c = 0;
    for (const auto& p : parts) {
      m.points.middleCols(c, p.cols()) = p;
      c += p.cols();
    }
    merged.push_back(std::move(m));
  }
  return merged;
}

std::vector<SE3> yawCandidates(const std::vector<double>& yaw_deg, int direction) {
  std::vector<SE3> out;
  for (const double a : yaw_deg)
    if (direction == 0 || a * direction > 0.0)
      out.push_back(makeSE3(rotationFromRpy(Vec3(0.0, 0.0, a * kDeg)), Vec3::Zero()));
  return out;
}

int turnDirection(const std::vector<SE3>& T_0_i) {
  // A vote of the steps that turn by more than 1 deg, so that a few wrong ICP steps (of a drifting
  // base run) do not flip it; no clear majority (2:1) is no direction.
  int forward = 0, backward = 0;
  for (std::size_t i = 1; i < T_0_i.size(); ++i) {
    // Yaw of the step: the rotated x axis projected on the base xy plane.
    const Vec3 x = (T_0_i[i - 1].inverse() * T_0_i[i]).linear().col(0);
    const double yaw = std::atan2(x.y(), x.x());
    if (yaw > 1.0 * kDeg) ++forward;
    if (yaw < -1.0 * kDeg) ++backward;
  }
  if (forward > 0 && forward >= 2 * backward) return 1;
  if (backward > 0 && backward >= 2 * forward) return -1;
  return 0;
}

bool odometryConnected(const OdometryResult& r, double min_share) {
  if (!r.ok) return false;
  for (std::size_t i = 1; i < r.inlier_share.size(); ++i)
    if (r.inlier_share[i] < min_share) return false;
  return true;
}

std::vector<SE3> posesAtEveryScan(const OdometryResult& r, const std::vector<Scan>& scans) {
  if (r.scan_index.size() == scans.size() || r.T_0_i.empty()) return r.T_0_i;
  std::vector<std::int64_t> stamps;
  for (const std::size_t i : r.scan_index) stamps.push_back(scans[i].stamp_ns);
  const PoseTrack track(stamps, r.T_0_i);
  std::vector<SE3> out;
  if (track.empty()) return out;
  for (const Scan& scan : scans) {
    const std::optional<SE3> T = track.at(scan.stamp_ns);
    if (!T) return {};
    out.push_back(*T);
  }
  return out;
}

OdometryResult rigScanToMapOdometry(const RigScans& rig, const RigOdometrySettings& s, const LogFn& log) {
  OdometrySettings od = s.odometry;
  od.max_stride = s.max_scan_stride;
  // scanToMapOdometry tries first_step_candidates (relative to the previous pose) at every step
  // whose prediction registers less than half the scan: the yaw search across a gap.
  od.first_step_candidates = yawCandidates(s.search_yaw_deg, s.turn_direction);
  od.min_inlier_share = s.min_rig_inlier_share;
  return scanToMapOdometry(mergeRigScans(rig, s), od, log, "rig odometry");
}

namespace {
// Where the rig odometry cannot help, a base run that registered every scan is still used (as
// before the rig odometry existed), with the reason kept as a warning.
InitialTrajectory keepBase(InitialTrajectory* t) {
  if (t->base.ok) {
    t->ok = true;
    t->T_0_i = t->base_poses;
    t->source = "icp";
    t->message += "; kept the base-only trajectory";
  }
  return *t;
}
}  // namespace

InitialTrajectory initialTrajectory(const std::vector<std::vector<Scan>>& scan_sets,
                                    const std::vector<std::optional<SE3>>& T_B_L, const RigOdometrySettings& s,
                                    const LogFn& log) {
  InitialTrajectory out;
  if (scan_sets.empty() || scan_sets[0].empty()) {
    out.message = "no base scans";
    return out;
  }
  OdometrySettings od = s.odometry;
  od.max_stride = s.max_scan_stride;
  out.base = scanToMapOdometry(scan_sets[0], od, log, "initial trajectory");
  if (out.base.ok) {
    out.base_poses = posesAtEveryScan(out.base, scan_sets[0]);
    if (out.base_poses.size() != scan_sets[0].size()) {
      out.base.ok = false;
      out.base.message = "the registered scans' stamps do not increase";
    }
  }
  out.base_min_inlier_share = 1.0;
  for (std::size_t i = 1; i < out.base.inlier_share.size(); ++i)
    out.base_min_inlier_share = std::min(out.base_min_inlier_share, out.base.inlier_share[i]);
  if (odometryConnected(out.base, s.min_base_inlier_share)) {
    out.ok = true;
    out.T_0_i = out.base_poses;
    out.source = "icp";
    return out;
  }
  // Which base step did not connect.
  std::string why = out.base.ok ? "" : out.base.message;
  if (out.base.ok) {
    for (std::size_t i = 1; i < out.base.inlier_share.size(); ++i) {
      if (out.base.inlier_share[i] < s.min_base_inlier_share) {
        why = "base scan " + std::to_string(i) + " shares " + percent(out.base.inlier_share[i]) +
              " of its points with the map of the earlier ones (< " + percent(s.min_base_inlier_share) + ")";
        break;
      }
    }
  }
  RigScans rig;
  rig.scan_sets = scan_sets;
  rig.T_B_L.assign(scan_sets.size(), SE3::Identity());
  for (std::size_t k = 1; k < scan_sets.size(); ++k) {
    if (k >= T_B_L.size() || !T_B_L[k]) {
      out.message = "the base lidar alone does not connect the scans (" + why +
                    ") and the rig odometry needs every lidar's initial extrinsic (lidar " + std::to_string(k) +
                    " is `auto`)";
      return keepBase(&out);
    }
    rig.T_B_L[k] = *T_B_L[k];
  }
  if (scan_sets.size() < 2) {
    out.message = "the base lidar alone does not connect the scans (" + why + ") and there is no other lidar";
    return keepBase(&out);
  }
  RigOdometrySettings rs = s;
  if (rs.turn_direction == 0) rs.turn_direction = turnDirection(out.base.T_0_i);
  if (log) log("initial trajectory: the base alone does not connect the scans (" + why + "); rig odometry over all lidars");
  out.rig = rigScanToMapOdometry(rig, rs, log);
  if (!out.rig.ok) {
    out.message = "neither the base lidar (" + why + ") nor the rig (" + out.rig.message + ") connects the scans";
    return keepBase(&out);
  }
  const std::vector<SE3> rig_poses = posesAtEveryScan(out.rig, scan_sets[0]);
  if (rig_poses.size() != scan_sets[0].size()) {
    out.message = "the rig odometry's registered scans' stamps do not increase";
    return keepBase(&out);
  }
  out.ok = true;
  out.T_0_i = rig_poses;
  out.source = "rig icp";
  out.message = "the base lidar alone does not connect the scans (" + why +
                "): trajectory from the rig odometry over all lidars through their initial extrinsics";
  return out;
}

}  // namespace rigcal

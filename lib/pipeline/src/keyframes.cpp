#include "rigcal/pipeline/keyframes.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <utility>

namespace rigcal {

namespace {
constexpr double kDegToRad = M_PI / 180.0;
}

std::vector<Keyframe> selectKeyframes(const std::vector<std::int64_t>& stamps_ns, const std::vector<SE3>& T_W_B,
                                      const KeyframeSettings& settings) {
  std::vector<Keyframe> out;
  const std::size_t n = std::min(stamps_ns.size(), T_W_B.size());
  if (n == 0) return out;
  auto make = [&](std::size_t i) { return Keyframe{i, stamps_ns[i], T_W_B[i]}; };

  if (!settings.stop_and_go) {
    out.push_back(make(0));
    for (std::size_t i = 1; i < n; ++i) {
      const SE3& last = out.back().T_W_B;
      if (rotationDistance(last, T_W_B[i]) >= settings.angle_deg * kDegToRad ||
          translationDistance(last, T_W_B[i]) >= settings.distance_m)
        out.push_back(make(i));
    }
    return out;
  }

  // Stop-and-go: runs of consecutive still scans.
  std::vector<std::pair<std::size_t, std::size_t>> runs;  // [first, last]
  runs.push_back({0, 0});
  for (std::size_t i = 1; i < n; ++i) {
    const bool still = rotationDistance(T_W_B[i - 1], T_W_B[i]) < settings.still_angle_deg * kDegToRad &&
                       translationDistance(T_W_B[i - 1], T_W_B[i]) < settings.still_distance_m;
    if (still)
      runs.back().second = i;
    else
      runs.push_back({i, i});
  }
  const bool any_stop = std::any_of(runs.begin(), runs.end(), [](const auto& r) { return r.second > r.first; });
  for (const auto& [first, last] : runs)
    if (!any_stop || last > first) out.push_back(make(first + (last - first) / 2));
  return out;
}

AssignmentResult assignScans(const std::vector<Keyframe>& keyframes, const PoseTrack& base,
                             const std::vector<std::int64_t>& stamps_ns, std::int64_t max_dt_ns,
                             std::int64_t max_extrapolation_ns) {
  AssignmentResult r;
  for (std::size_t s = 0; s < stamps_ns.size(); ++s) {
    const std::int64_t t = stamps_ns[s];
    std::size_t best = keyframes.size();
    std::int64_t best_dt = 0;
    for (std::size_t k = 0; k < keyframes.size(); ++k) {
      const std::int64_t dt = t - keyframes[k].stamp_ns;
      if (best == keyframes.size() || std::llabs(dt) < std::llabs(best_dt)) best = k, best_dt = dt;
    }
    const std::optional<SE3> T = base.at(t, max_extrapolation_ns);
    if (best == keyframes.size() || std::llabs(best_dt) > max_dt_ns || !T) {
      r.unassigned.push_back(s);
      continue;
    }
    ScanAssignment a;
    a.scan = s;
    a.keyframe = best;
    a.dt_ns = best_dt;
    a.T_W_B = *T;
    a.T_Bk_B = keyframes[best].T_W_B.inverse() * *T;
    r.assigned.push_back(a);
  }
  return r;
}

}  // namespace rigcal

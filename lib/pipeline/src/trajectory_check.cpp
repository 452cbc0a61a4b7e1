#include "rigcal/pipeline/trajectory_check.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace rigcal {

namespace {

std::string stamp(std::int64_t ns) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(3);
  os << 1e-9 * static_cast<double>(ns);
  return os.str();
}

std::string number(double v) {
  std::ostringstream os;
  os.precision(3);
  os << v;
  return os.str();
}

}  // namespace

TrajectoryCheck checkTrajectory(const RigProblem& problem, const RigState& state,
                                const std::vector<std::int64_t>& stamps, const ConnectivitySettings& s) {
  TrajectoryCheck out;
  out.connectivity = keyframeConnectivity(problem, state, s);
  const KeyframeConnectivity& c = out.connectivity;
  out.ok = c.ok();
  const int M = static_cast<int>(c.component.size());
  for (int j = 0; j < M; ++j) {
    out.worst_stddev_rotation_deg = std::max(out.worst_stddev_rotation_deg, c.stddev_rotation_rad[j] * 180.0 / M_PI);
    out.worst_stddev_translation_m = std::max(out.worst_stddev_translation_m, c.stddev_translation_m[j]);
  }
  const auto name = [&](int j) {
    return j < static_cast<int>(stamps.size()) ? stamp(stamps[j]) + " s" : "#" + std::to_string(j);
  };
  for (const auto& [a, b] : c.looseGroups()) {
    std::string what = a == b ? "keyframe " + std::to_string(a) + " (" + name(a) + ")"
                              : "keyframes " + std::to_string(a) + "-" + std::to_string(b) + " (" + name(a) +
                                    " to " + name(b) + ")";
    bool unlinked = false;
    double rot = 0.0, trans = 0.0;
    for (int j = a; j <= b; ++j) {
      unlinked = unlinked || c.component[j] != 0;
      rot = std::max(rot, c.stddev_rotation_rad[j] * 180.0 / M_PI);
      trans = std::max(trans, c.stddev_translation_m[j]);
    }
    if (unlinked)
      what += ": no feature is observed by scans of these and of the other keyframes";
    else
      what += ": held to the rest of the trajectory only to +-" + number(rot) + " deg / +-" + number(trans) +
              " m (marginal 1-sigma; limits " + number(s.max_stddev_rotation_deg) + " deg / " +
              number(s.max_stddev_translation_m) + " m)";
    out.warnings.push_back(what + "; the group may be displaced as a whole and the map split there "
                                  "(a gap between stops that no lidar spans)");
  }
  return out;
}

}  // namespace rigcal

// Keyframe selection on the base lidar (pipeline/keyframes.h).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace rigcal {

struct KeyframeSettings {
  double angle_deg = 10.0;   ///< a new keyframe after this much base rotation [deg]
  double distance_m = 0.5;   ///< ... or this much base travel [m]
  /// Stop-and-go capture: one keyframe per stop (scans between stops are skipped).
  bool stop_and_go = false;
  double still_angle_deg = 0.2;   ///< consecutive scans closer than this are one stop [deg]
  double still_distance_m = 0.02; ///< ... and closer than this [m]
  /// True when every field is in range; else false with the field and the value in *why.
  bool isValid(std::string* why = nullptr) const;
};


}  // namespace rigcal

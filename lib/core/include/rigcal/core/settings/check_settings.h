// The thresholds of `rigcal check` (pipeline/check.h): what a capture must show before it is worth
// calibrating. Config section `check` (docs/config.md); `rigcal check --min-rotation-deg`
// overrides min_rotation_deg.
#pragma once

#include <string>

namespace rigcal {

struct CheckThresholds {
  /// Sweep captures: the base trajectory must turn at least this much about some axis (a turntable
  /// half-turn) so each lidar sees what the base saw from other headings and the hand-eye motions
  /// vary [deg]. Static captures have no rotation requirement.
  double min_rotation_deg = 180.0;
  /// Each non-base lidar must share at least this many plane features with the base [features].
  int min_covisible_features = 20;
  /// Each lidar must see at least this many plane features [features].
  int min_planes = 20;
  /// True when every threshold is >= 0 (and finite); else false with the field and the value in *why.
  bool isValid(std::string* why = nullptr) const;
};

}  // namespace rigcal

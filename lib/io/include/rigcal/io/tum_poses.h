// TUM trajectory files (DESIGN.md "Files", poses.txt): one pose per line,
// `stamp tx ty tz qx qy qz qw`, stamp in seconds, T_W_B mapping base-lidar points into the world.
// Lines starting with '#' and blank lines are comments. Stamps are kept as integer nanoseconds,
// parsed from the decimal text so that sub-microsecond stamps survive.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rigcal/core/pose_track.h"

namespace rigcal {

/// Reads a TUM file. Throws rigcal::Error (kData) "<path>:<line>: ..." for a wrong value count, a
/// non-number, a quaternion whose norm is off 1 by more than 1e-3 (others are normalised), and
/// duplicate or decreasing stamps; and for a missing file or one without poses.
std::vector<StampedPose> readTumPoses(const std::string& path);

/// Writes a TUM file (stamp with 9 decimals, translation and quaternion with 9 decimals, qw >= 0).
/// Throws rigcal::Error (kData) when the file cannot be written.
void writeTumPoses(const std::string& path, const std::vector<StampedPose>& poses);

/// Parses a decimal seconds text ("1700000000.123456789", "-0.5", "12") into nanoseconds; digits
/// past the ninth decimal are rounded; exponent forms ("1.7e9") go through double. False for
/// anything that is not a number.
bool parseStampSeconds(const std::string& text, std::int64_t* stamp_ns);

/// Formats nanoseconds as decimal seconds with 9 decimals.
std::string formatStampSeconds(std::int64_t stamp_ns);

}  // namespace rigcal

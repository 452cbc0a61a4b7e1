// Internal: the start every decoded message shares. ROS 2 CDR (OMG CDR / XCDR1 as Fast DDS and
// Cyclone DDS write it for ROS 2): a 4-byte encapsulation header {0x00, 0x00 = big-endian CDR or
// 0x01 = little-endian CDR, 2 option bytes}, then the fields with each primitive aligned to its
// size relative to the byte after that header; strings are u32 length (with the NUL) + bytes + NUL,
// sequences u32 count + elements. ROS 1 (http://wiki.ros.org/msg, "Serialization"): little-endian,
// packed, strings and arrays u32 length + bytes/elements, std_msgs/Header = {u32 seq, time stamp,
// string frame_id}. ROS 2 std_msgs/Header = {builtin_interfaces/Time {int32 sec, uint32 nanosec},
// string frame_id}.
#pragma once

#include <cstdint>
#include <string>

#include "cursor.h"
#include "rigcal/io/bag/bag_reader.h"

namespace rigcal::bag {

/// A cursor on `data` positioned after the CDR encapsulation (ROS 2) or at byte 0 (ROS 1).
Cursor messageCursor(std::string_view data, MessageEncoding encoding, const ByteOrigin& origin, const char* type);

/// Reads std_msgs/Header; returns header.stamp [ns].
std::int64_t readHeaderStamp(Cursor& c, MessageEncoding encoding);

/// A ROS string: CDR (NUL-terminated length) or ROS 1 (plain length).
std::string readString(Cursor& c, MessageEncoding encoding, const char* what);

}  // namespace rigcal::bag

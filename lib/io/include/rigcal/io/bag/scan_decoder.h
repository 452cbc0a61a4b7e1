// Lidar messages of a bag -> rigcal::Scan: sensor_msgs/PointCloud2 in any field layout and
// livox_ros_driver(2)/CustomMsg, each in ROS 2 CDR or ROS 1 serialisation.
//
// Scan contract (lib/core/scan.h): points in the message's frame (the lidar frame) [m], stamp_ns =
// header.stamp, time_s = each point's time minus header.stamp [s], intensity when the message has
// one. Points with a non-finite coordinate (organised clouds mark missing returns with NaN) are
// dropped, with their intensity and time. Per-point time, when `time_field` is empty, is the first
// of these fields the cloud has (docs/input-formats.md "Per-point time"):
//   time         relative to header.stamp, seconds            (Velodyne; any numeric type)
//   t            relative to header.stamp, nanoseconds        (Ouster; uint32)
//   offset_time  relative to header.stamp, nanoseconds        (Livox; uint32)
//   timestamp    absolute, seconds, or nanoseconds when |value| > 1e12  (Hesai, Robosense: float64 s;
//                Livox ROS 2 driver: float64 ns)
// Intensity is the field `intensity`, else `reflectivity`, as float.
#pragma once

#include <string>
#include <string_view>

#include "rigcal/core/scan.h"
#include "rigcal/io/bag/bag_reader.h"

namespace rigcal::bag {

enum class ScanMessageType {
  kPointCloud2,  ///< sensor_msgs/PointCloud2 (ROS 1 "sensor_msgs/PointCloud2", ROS 2 ".../msg/PointCloud2")
  kLivoxCustom,  ///< livox_ros_driver2/CustomMsg or livox_ros_driver/CustomMsg (per-point offset_time)
};

/// The decoder for a topic's type; throws a kData Error naming `file` for any other type.
ScanMessageType scanMessageType(const TopicInfo& topic, const std::string& file);

enum class TimeUnit { kSeconds, kNanoseconds };

struct ScanDecodeOptions {
  std::string time_field;                  ///< per-point time field; "" = the conventions above, "none" = no times
  TimeUnit time_unit = TimeUnit::kSeconds; ///< unit of an explicit time_field
  bool time_absolute = false;              ///< an explicit time_field is absolute (else relative to header.stamp)
};

/// Decodes one sensor_msgs/PointCloud2. Errors (kData) name the file and byte of `origin`.
Scan decodePointCloud2(std::string_view data, MessageEncoding encoding, const ByteOrigin& origin,
                       const ScanDecodeOptions& options = {});
/// The same from a message read by slices (BagMessage::body): the points are decoded a slice of
/// body.slice_bytes at a time, so the message is never held whole beside the scan; the result is
/// the whole-message decoder's, bit for bit, and so is every error (a message it cannot slice is
/// read whole and decoded by it).
Scan decodePointCloud2(const MessageBody& body, MessageEncoding encoding, const ByteOrigin& origin,
                       const ScanDecodeOptions& options = {});
/// Decodes one livox CustomMsg: per-point time = timebase + offset_time [ns], relative to header.stamp.
Scan decodeLivoxCustom(std::string_view data, MessageEncoding encoding, const ByteOrigin& origin);
/// Dispatch on the type (a CustomMsg in a `body` is read whole).
Scan decodeScan(const BagMessage& message, ScanMessageType type, MessageEncoding encoding,
                const ScanDecodeOptions& options = {});

}  // namespace rigcal::bag

// Type dispatch for decodeScan().
#include "rigcal/core/error.h"
#include "rigcal/io/bag/scan_decoder.h"

namespace rigcal::bag {

ScanMessageType scanMessageType(const TopicInfo& topic, const std::string& file) {
  const std::string& t = topic.type;
  if (t == "sensor_msgs/PointCloud2" || t == "sensor_msgs/msg/PointCloud2") return ScanMessageType::kPointCloud2;
  if (t == "livox_ros_driver2/CustomMsg" || t == "livox_ros_driver2/msg/CustomMsg" ||
      t == "livox_ros_driver/CustomMsg" || t == "livox_ros_driver/msg/CustomMsg")
    return ScanMessageType::kLivoxCustom;
  throw Error(ErrorKind::kData, file, "unknown message type '" + t + "' on topic '" + topic.name +
                                          "' (rigcal reads sensor_msgs/PointCloud2 and livox_ros_driver2/CustomMsg)");
}

Scan decodeScan(const BagMessage& m, ScanMessageType type, MessageEncoding enc, const ScanDecodeOptions& options) {
  if (m.body && type == ScanMessageType::kPointCloud2) return decodePointCloud2(*m.body, enc, m.origin, options);
  if (m.body) {
    std::string whole;
    return decodeLivoxCustom(m.body->read(0, m.body->size(), whole), enc, m.origin);
  }
  if (type == ScanMessageType::kLivoxCustom) return decodeLivoxCustom(m.data, enc, m.origin);
  return decodePointCloud2(m.data, enc, m.origin, options);
}

}  // namespace rigcal::bag

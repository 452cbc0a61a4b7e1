// livox_ros_driver2/CustomMsg (and livox_ros_driver/CustomMsg, the same layout), as the Livox
// driver repositories define it:
//   std_msgs/Header header; uint64 timebase; uint32 point_num; uint8 lidar_id; uint8[3] rsvd;
//   CustomPoint[] points
//   CustomPoint: uint32 offset_time; float32 x; float32 y; float32 z; uint8 reflectivity;
//                uint8 tag; uint8 line
// A point's time is timebase + offset_time [ns]; rigcal stores it relative to header.stamp.
#include <cmath>

#include "message_header.h"
#include "rigcal/io/bag/scan_decoder.h"

namespace rigcal::bag {

Scan decodeLivoxCustom(std::string_view data, MessageEncoding enc, const ByteOrigin& origin) {
  Cursor c = messageCursor(data, enc, origin, "livox CustomMsg");
  Scan scan;
  scan.stamp_ns = readHeaderStamp(c, enc);
  const std::uint64_t timebase = c.u64("CustomMsg timebase");
  const std::size_t num_pos = c.pos();
  const std::uint32_t point_num = c.u32("CustomMsg point_num");
  c.u8("CustomMsg lidar_id");
  c.skip(3, "CustomMsg rsvd");
  const std::uint32_t n = c.u32("CustomMsg points count");
  if (n != point_num)
    c.failAt(num_pos, "mismatched sizes: CustomMsg point_num is " + std::to_string(point_num) + " but it holds " +
                          std::to_string(n) + " points");
  if (n > c.remaining() / 19) c.fail("truncated CustomMsg: " + std::to_string(n) + " points do not fit in " + std::to_string(c.remaining()) + " bytes");
  scan.points.resize(3, n);
  scan.intensity.reserve(n);
  scan.time_s.reserve(n);
  Eigen::Index k = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t offset_time = c.u32("CustomPoint offset_time");
    const float x = c.get<float>("CustomPoint x"), y = c.get<float>("CustomPoint y"), z = c.get<float>("CustomPoint z");
    const std::uint8_t reflectivity = c.u8("CustomPoint reflectivity");
    c.u8("CustomPoint tag");
    c.u8("CustomPoint line");
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) continue;
    scan.points.col(k++) = Eigen::Vector3f(x, y, z);
    scan.intensity.push_back(static_cast<float>(reflectivity));
    const std::int64_t t = static_cast<std::int64_t>(timebase + offset_time) - scan.stamp_ns;
    scan.time_s.push_back(static_cast<float>(static_cast<double>(t) * 1e-9));
  }
  scan.points.conservativeResize(3, k);
  return scan;
}

}  // namespace rigcal::bag

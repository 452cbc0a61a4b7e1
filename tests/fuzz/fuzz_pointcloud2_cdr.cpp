// libFuzzer target: the ROS 2 CDR sensor_msgs/PointCloud2 decoder on arbitrary message bytes -
// encapsulation header, std_msgs/Header, the PointField list, layout validation (datatypes,
// point_step, row_step, data size) and the per-point decoding of x y z, intensity and time, both
// byte orders. The first byte picks the per-point time rule so every branch is reached. A
// rigcal::Error is the expected outcome for malformed input; anything else is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "rigcal/core/error.h"
#include "rigcal/io/bag/scan_decoder.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  rigcal::bag::ScanDecodeOptions options;
  if (data[0] % 4 == 1) options.time_field = "none";
  if (data[0] % 4 == 2) {
    options.time_field = "t";
    options.time_unit = rigcal::bag::TimeUnit::kNanoseconds;
    options.time_absolute = true;
  }
  const std::string bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  const rigcal::bag::ByteOrigin origin{"fuzz.cdr", 0, -1, -1};
  try {
    const auto encoding = data[0] % 8 < 4 ? rigcal::bag::MessageEncoding::kCdr : rigcal::bag::MessageEncoding::kRos1;
    const rigcal::Scan scan = rigcal::bag::decodePointCloud2(bytes, encoding, origin, options);
    if (!scan.intensity.empty() && scan.intensity.size() != scan.size()) __builtin_trap();
    if (!scan.time_s.empty() && scan.time_s.size() != scan.size()) __builtin_trap();
  } catch (const rigcal::Error&) {
  }
  return 0;
}

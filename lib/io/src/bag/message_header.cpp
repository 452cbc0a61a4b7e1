#include "message_header.h"

#include <cstdio>

namespace rigcal::bag {

Cursor messageCursor(std::string_view data, MessageEncoding encoding, const ByteOrigin& origin, const char* type) {
  Cursor c(data, origin);
  if (encoding == MessageEncoding::kRos1) return c;
  if (data.size() < 4) c.fail(std::string("truncated ") + type + ": " + std::to_string(data.size()) + " bytes, no CDR header");
  const auto b0 = static_cast<unsigned char>(data[0]), b1 = static_cast<unsigned char>(data[1]);
  if (b0 != 0 || b1 > 1) {
    char hex[16];
    std::snprintf(hex, sizeof hex, "0x%02X%02X", b0, b1);
    c.fail(std::string("unsupported CDR encapsulation ") + hex + " in a " + type +
           " (rigcal reads plain CDR: 0x0000 big-endian, 0x0001 little-endian)");
  }
  c.skip(4, "CDR header");
  c.setBigEndian(b1 == 0);
  c.setCdrAlignment(4);
  return c;
}

std::int64_t readHeaderStamp(Cursor& c, MessageEncoding encoding) {
  std::int64_t sec = 0;
  std::uint32_t nsec = 0;
  if (encoding == MessageEncoding::kRos1) {
    c.u32("Header seq");
    sec = c.u32("Header stamp sec");
    nsec = c.u32("Header stamp nsec");
  } else {
    sec = c.get<std::int32_t>("Header stamp sec");
    nsec = c.u32("Header stamp nanosec");
  }
  readString(c, encoding, "Header frame_id");
  return sec * 1000000000 + static_cast<std::int64_t>(nsec);
}

std::string readString(Cursor& c, MessageEncoding encoding, const char* what) {
  if (encoding == MessageEncoding::kCdr) return c.cdrString(what);
  return std::string(c.prefixed32(what));
}

}  // namespace rigcal::bag

// Internal: chunk decompression for the bag readers. zstd (RFC 8878 frames), lz4 (the LZ4 frame
// format, which MCAP's "lz4" and ROS 1's roslz4 both use) and bzip2 (ROS 1 "bz2").
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "rigcal/io/bag/bag_reader.h"

namespace rigcal::bag {

/// Decompresses `in` (compression "" / "none": a copy) into `out`, which must come to exactly
/// `size` bytes. Errors (unsupported compression, corrupt or short stream) name `where`.
void decompressChunk(std::string_view compression, std::string_view in, std::uint64_t size,
                     std::string& out, const ByteOrigin& where);

/// CRC-32 (ISO-HDLC: reflected polynomial 0xEDB88320, as zlib's crc32), continued from `crc`.
std::uint32_t crc32(std::string_view data, std::uint32_t crc = 0);

}  // namespace rigcal::bag

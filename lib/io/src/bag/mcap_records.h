// Internal: the MCAP records rigcal reads, parsed from their content bytes.
// Specification: MCAP Format Specification, major version 0 (https://mcap.dev/spec): magic
// 0x89 'MCAP' 0x30 '\r' '\n'; every record is <opcode u8><content length u64><content>; integers
// little-endian; String = u32 length + UTF-8 bytes; Bytes = u32 (Schema data) or u64 (Chunk
// records) length + bytes; Map = u32 byte length + entries. Fields past the ones below (a later
// minor revision) are skipped, as the specification asks.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <string_view>

#include "cursor.h"

namespace rigcal::bag::mcap {

inline constexpr std::string_view kMagic{"\x89MCAP0\r\n", 8};
inline constexpr std::uint64_t kRecordHeader = 9;  ///< opcode + u64 length
inline constexpr std::uint64_t kFooterRecord = kRecordHeader + 20;

enum Opcode : std::uint8_t {
  kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05, kChunk = 0x06,
  kMessageIndex = 0x07, kChunkIndex = 0x08, kAttachment = 0x09, kAttachmentIndex = 0x0A, kStatistics = 0x0B,
  kMetadata = 0x0C, kMetadataIndex = 0x0D, kSummaryOffset = 0x0E, kDataEnd = 0x0F,
};

/// True for the opcodes of major version 0 (0x01-0x0F) and the private range (0x80-0xFF).
bool knownOrPrivate(std::uint8_t op);  // the opcode table: spec section "Records"
std::string opcodeName(std::uint8_t op);

struct Schema {
  std::uint16_t id = 0;
  std::string name, encoding;
};
struct Channel {
  std::uint16_t id = 0, schema_id = 0;
  std::string topic, message_encoding;
};
struct MessageHeader {  ///< a Message record without its data
  std::uint16_t channel_id = 0;
  std::uint64_t log_time = 0;
};
struct ChunkHeader {  ///< a Chunk record; `records` views the (compressed) record bytes
  std::uint64_t start_time = 0, end_time = 0, uncompressed_size = 0;
  std::uint32_t uncompressed_crc = 0;
  std::string compression;
  std::string_view records;
  std::size_t records_pos = 0;  ///< offset of `records` in the record content
};
struct ChunkIndex {
  std::uint64_t start_time = 0, end_time = 0, chunk_offset = 0, chunk_length = 0;
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;
  std::string compression;
  std::uint64_t compressed_size = 0, uncompressed_size = 0;
};
struct Statistics {
  std::uint64_t message_count = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};
struct Footer {
  std::uint64_t summary_start = 0, summary_offset_start = 0;
  std::uint32_t summary_crc = 0;
};

Schema parseSchema(Cursor& c);
Channel parseChannel(Cursor& c);
/// Leaves the cursor at the message data.
MessageHeader parseMessageHeader(Cursor& c);
ChunkHeader parseChunk(Cursor& c);
ChunkIndex parseChunkIndex(Cursor& c);
Statistics parseStatistics(Cursor& c);
Footer parseFooter(Cursor& c);

}  // namespace rigcal::bag::mcap

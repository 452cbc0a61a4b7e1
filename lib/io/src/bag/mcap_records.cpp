#include "mcap_records.h"

#include <cstdio>

namespace rigcal::bag::mcap {

bool knownOrPrivate(std::uint8_t op) { return (op >= kHeader && op <= kDataEnd) || op >= 0x80; }

std::string opcodeName(std::uint8_t op) {
  static const char* names[] = {"", "Header", "Footer", "Schema", "Channel", "Message", "Chunk",
                                "MessageIndex", "ChunkIndex", "Attachment", "AttachmentIndex", "Statistics",
                                "Metadata", "MetadataIndex", "SummaryOffset", "DataEnd"};
  char hex[8];
  std::snprintf(hex, sizeof hex, "0x%02X", op);
  if (op >= kHeader && op <= kDataEnd) return std::string(names[op]) + " (" + hex + ")";
  return std::string(op >= 0x80 ? "private record " : "unknown opcode ") + hex;
}

namespace {

std::string str(Cursor& c, const char* what) { return std::string(c.prefixed32(what)); }

std::map<std::uint16_t, std::uint64_t> u16u64Map(Cursor& c, const char* what) {
  const std::uint32_t len = c.u32(what);
  if (len % 10 != 0)
    c.fail(std::string(what) + ": a map of " + std::to_string(len) +
           " bytes is not a whole number of (u16, u64) entries");
  Cursor m = c.sub(len, what);
  std::map<std::uint16_t, std::uint64_t> out;
  while (!m.atEnd()) {
    const std::uint16_t k = m.u16(what);
    out[k] = m.u64(what);
  }
  return out;
}

}  // namespace

Schema parseSchema(Cursor& c) {
  Schema s;
  s.id = c.u16("Schema id");
  s.name = str(c, "Schema name");
  s.encoding = str(c, "Schema encoding");
  c.prefixed32("Schema data");
  return s;
}

Channel parseChannel(Cursor& c) {
  Channel ch;
  ch.id = c.u16("Channel id");
  ch.schema_id = c.u16("Channel schema_id");
  ch.topic = str(c, "Channel topic");
  ch.message_encoding = str(c, "Channel message_encoding");
  c.prefixed32("Channel metadata");
  return ch;
}

MessageHeader parseMessageHeader(Cursor& c) {
  MessageHeader m;
  m.channel_id = c.u16("Message channel_id");
  c.u32("Message sequence");
  m.log_time = c.u64("Message log_time");
  c.u64("Message publish_time");
  return m;
}

ChunkHeader parseChunk(Cursor& c) {
  ChunkHeader h;
  h.start_time = c.u64("Chunk message_start_time");
  h.end_time = c.u64("Chunk message_end_time");
  h.uncompressed_size = c.u64("Chunk uncompressed_size");
  h.uncompressed_crc = c.u32("Chunk uncompressed_crc");
  h.compression = str(c, "Chunk compression");
  const std::uint64_t n = c.u64("Chunk records length");
  h.records_pos = c.pos();
  h.records = c.bytes(n, "Chunk records");
  return h;
}

ChunkIndex parseChunkIndex(Cursor& c) {
  ChunkIndex x;
  x.start_time = c.u64("ChunkIndex message_start_time");
  x.end_time = c.u64("ChunkIndex message_end_time");
  x.chunk_offset = c.u64("ChunkIndex chunk_start_offset");
  x.chunk_length = c.u64("ChunkIndex chunk_length");
  x.message_index_offsets = u16u64Map(c, "ChunkIndex message_index_offsets");
  c.u64("ChunkIndex message_index_length");
  x.compression = str(c, "ChunkIndex compression");
  x.compressed_size = c.u64("ChunkIndex compressed_size");
  x.uncompressed_size = c.u64("ChunkIndex uncompressed_size");
  return x;
}

Statistics parseStatistics(Cursor& c) {
  Statistics s;
  s.message_count = c.u64("Statistics message_count");
  c.u16("Statistics schema_count");
  c.u32("Statistics channel_count");
  c.u32("Statistics attachment_count");
  c.u32("Statistics metadata_count");
  c.u32("Statistics chunk_count");
  c.u64("Statistics message_start_time");
  c.u64("Statistics message_end_time");
  s.channel_message_counts = u16u64Map(c, "Statistics channel_message_counts");
  return s;
}

Footer parseFooter(Cursor& c) {
  Footer f;
  f.summary_start = c.u64("Footer summary_start");
  f.summary_offset_start = c.u64("Footer summary_offset_start");
  f.summary_crc = c.u32("Footer summary_crc");
  return f;
}

}  // namespace rigcal::bag::mcap

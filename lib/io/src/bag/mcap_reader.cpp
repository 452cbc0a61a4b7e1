// MCAP reader (https://mcap.dev/spec, major version 0). With a summary section (Statistics with
// per-channel counts and Chunk Index records) the topics come from the summary and chunks are read
// by index; without one the data section is scanned once at open, one chunk at a time, to list
// channels, count messages and note each chunk's time range. CRCs are checked where the writer set
// them (non-zero): the summary CRC at open, each chunk's uncompressed CRC when it is loaded, and the
// data-section CRC (DataEnd) during a linear scan.
#include <algorithm>
#include <map>
#include <set>

#include "bag_fail.h"
#include "chunk_merger.h"
#include "cursor.h"
#include "decompress.h"
#include "mcap_records.h"
#include "readers.h"
#include "rigcal/core/error.h"

namespace rigcal::bag {

namespace {

using namespace mcap;

/// A span of the data section whose messages are loaded together: a Chunk record, or a run of
/// top-level Message records.
struct Block {
  std::uint64_t offset = 0, length = 0;  ///< the record (or run of records), whole
  bool is_chunk = true;
  std::uint64_t start_time = 0;
  std::set<std::uint16_t> channels;  ///< channels with messages here (empty: unknown)
};

class McapReader final : public BagReader {
 public:
  McapReader(std::unique_ptr<ByteSource> src, const ReadLimits& limits) : src_(std::move(src)), limits_(limits) {
    open();
  }
  const std::string& path() const override { return src_->name(); }
  std::string formatName() const override { return "mcap"; }
  bool indexed() const override { return indexed_; }
  const std::vector<TopicInfo>& topics() const override { return topics_; }

  void select(const std::vector<std::size_t>& topics) override {
    std::set<std::uint16_t> chans;
    for (const auto& [id, t] : channel_topic_)
      if (std::find(topics.begin(), topics.end(), t) != topics.end()) chans.insert(id);
    selected_ = chans;
    std::vector<BlockRef> refs;
    for (std::size_t i = 0; i < blocks_.size(); ++i) {
      const auto& b = blocks_[i];
      const bool any = b.channels.empty() || std::any_of(b.channels.begin(), b.channels.end(),
                                                         [&](std::uint16_t c) { return chans.count(c) > 0; });
      if (any && !chans.empty()) refs.push_back({static_cast<std::int64_t>(b.start_time), i});
    }
    merger_.reset(std::move(refs), [this](std::size_t id, std::vector<PendingMessage>& out) { load(id, out); });
  }
  bool next(BagMessage& out) override { return merger_.next(out); }
  std::size_t peakChunksInMemory() const override { return merger_.peakResidentBlocks(); }

 private:
  std::string_view readAt(std::uint64_t off, std::uint64_t n, std::string& buf, const char* what) const {
    if (n > limits_.max_chunk_bytes)
      bagFailAt(path(), off, std::string(what) + " of " + std::to_string(n) + " bytes exceeds the reader's limit of " +
                                 std::to_string(limits_.max_chunk_bytes) + " bytes (corrupt length?)");
    return src_->read(off, n, buf, what);
  }
  ByteOrigin at(std::uint64_t off) const { return ByteOrigin{path(), off, -1}; }

  /// Reads the 9-byte record header at `off`: opcode and content length, range-checked.
  std::pair<std::uint8_t, std::uint64_t> recordHeader(std::uint64_t off, std::uint64_t end) const {
    std::string buf;
    Cursor c(readAt(off, kRecordHeader, buf, "record header"), at(off));
    const std::uint8_t op = c.u8("opcode");
    const std::uint64_t len = c.u64("record length");
    if (len > end - off - kRecordHeader)
      bagFailAt(path(), off, "truncated record: " + opcodeName(op) + " claims " + std::to_string(len) +
                                 " content bytes but only " + std::to_string(end - off - kRecordHeader) +
                                 " remain before byte " + std::to_string(end));
    return {op, len};
  }

  void open() {
    std::string buf;
    const std::uint64_t size = src_->size();
    const std::string_view head = readAt(0, std::min<std::uint64_t>(size, 8), buf, "magic");
    if (head != kMagic) bagFailAt(path(), 0, "wrong magic: not an MCAP file (expected 0x89 'MCAP0' CR LF)");
    if (size < 8 + kRecordHeader + kFooterRecord + 8)
      bagFailAt(path(), size, "truncated file: " + std::to_string(size) + " bytes is too short for an MCAP file");
    const auto [op, len] = recordHeader(8, size);
    if (op != kHeader) bagFailAt(path(), 8, "the first record is " + opcodeName(op) + ", expected Header (0x01)");
    data_start_ = 8 + kRecordHeader + len;
    if (readAt(size - 8, 8, buf, "trailing magic") != kMagic)
      bagFailAt(path(), size - 8, "truncated file: it does not end with the MCAP magic (cut while recording?)");
    footer_at_ = size - 8 - kFooterRecord;
    Cursor fc(readAt(footer_at_, kFooterRecord, buf, "Footer"), at(footer_at_));
    if (fc.u8("opcode") != kFooter || fc.u64("Footer length") != 20)
      bagFailAt(path(), footer_at_, "no Footer record before the trailing magic");
    const Footer footer = parseFooter(fc);
    indexed_ = footer.summary_start != 0 && readSummary(footer);
    if (!indexed_) scanLinear();
  }

  std::size_t topicFor(const Channel& ch, const std::map<std::uint16_t, Schema>& schemas, std::uint64_t off) {
    const auto s = schemas.find(ch.schema_id);
    const std::string type = s != schemas.end() ? s->second.name : std::string();
    if (ch.schema_id != 0 && s == schemas.end())
      bagFailAt(path(), off, "Channel " + std::to_string(ch.id) + " names schema " + std::to_string(ch.schema_id) +
                                 " before any Schema record with that id");
    for (std::size_t i = 0; i < topics_.size(); ++i)
      if (topics_[i].name == ch.topic) {
        if (topics_[i].type != type || topics_[i].encoding != ch.message_encoding)
          bagFailAt(path(), off, "topic '" + ch.topic + "' is recorded as both " + topics_[i].type + " (" +
                                     topics_[i].encoding + ") and " + type + " (" + ch.message_encoding + ")");
        return i;
      }
    topics_.push_back({ch.topic, type, ch.message_encoding, 0});
    return topics_.size() - 1;
  }

  void addChannel(const Channel& ch, std::uint64_t off) {
    const auto it = channel_topic_.find(ch.id);
    const std::size_t t = topicFor(ch, schemas_, off);
    if (it != channel_topic_.end() && it->second != t)
      bagFailAt(path(), off, "Channel id " + std::to_string(ch.id) + " is redefined with another topic");
    channel_topic_[ch.id] = t;
  }

  /// Indexed open from the summary; false when the summary lacks what is needed (then scan).
  bool readSummary(const Footer& f) {
    if (f.summary_start < data_start_ || f.summary_start > footer_at_)
      bagFailAt(path(), footer_at_, "Footer summary_start " + std::to_string(f.summary_start) + " lies outside the file's data");
    std::string buf;
    const std::uint64_t n = footer_at_ - f.summary_start;
    const std::string_view summary = readAt(f.summary_start, n, buf, "summary section");
    if (f.summary_crc != 0) {
      std::string fb;
      const std::uint32_t crc = crc32(readAt(footer_at_, kRecordHeader + 16, fb, "Footer"), crc32(summary));
      if (crc != f.summary_crc)
        bagFailAt(path(), f.summary_start, "bad CRC: summary section CRC is " + std::to_string(crc) +
                                               ", the Footer says " + std::to_string(f.summary_crc));
    }
    std::vector<Channel> channels;
    std::vector<std::uint64_t> channel_offsets;
    std::vector<ChunkIndex> chunks;
    bool have_stats = false;
    Statistics stats;
    Cursor c(summary, at(f.summary_start));
    while (!c.atEnd()) {
      const std::uint64_t off = f.summary_start + c.pos();
      const std::uint8_t op = c.u8("opcode");
      Cursor r = c.sub(c.u64("record length"), "summary record");
      if (op == kSchema) {
        const Schema s = parseSchema(r);
        schemas_[s.id] = s;
      } else if (op == kChannel) {
        channels.push_back(parseChannel(r));
        channel_offsets.push_back(off);
      } else if (op == kChunkIndex) {
        chunks.push_back(parseChunkIndex(r));
      } else if (op == kStatistics) {
        stats = parseStatistics(r);
        have_stats = true;
      } else if (!knownOrPrivate(op)) {
        bagFailAt(path(), off, opcodeName(op) + " in the summary section");
      }
    }
    if (!have_stats || (stats.message_count > 0 && chunks.empty())) return false;
    std::uint64_t counted = 0;
    for (const auto& [id, n] : stats.channel_message_counts) counted += n;
    if (counted != stats.message_count) return false;
    for (std::size_t i = 0; i < channels.size(); ++i) addChannel(channels[i], channel_offsets[i]);
    for (const auto& [id, count] : stats.channel_message_counts) {
      const auto it = channel_topic_.find(id);
      if (it == channel_topic_.end()) return false;
      topics_[it->second].message_count += count;
    }
    for (const auto& x : chunks) {
      if (x.chunk_offset < data_start_ || x.chunk_offset >= f.summary_start || x.chunk_length > f.summary_start - x.chunk_offset)
        bagFailAt(path(), f.summary_start, "ChunkIndex points at bytes [" + std::to_string(x.chunk_offset) + ", +" +
                                               std::to_string(x.chunk_length) + ") outside the data section");
      Block b;
      b.offset = x.chunk_offset;
      b.length = x.chunk_length;
      b.start_time = x.start_time;
      for (const auto& [id, o] : x.message_index_offsets) b.channels.insert(id);
      blocks_.push_back(b);
    }
    return true;
  }

  void scanLinear() {
    topics_.clear();
    channel_topic_.clear();
    schemas_.clear();
    blocks_.clear();
    std::string head;
    std::uint32_t crc = crc32(readAt(0, data_start_, head, "Header"));
    std::uint64_t off = data_start_;
    Block run;  // the current run of top-level messages
    run.is_chunk = false;
    auto flush = [&] {
      if (run.length > 0) blocks_.push_back(run);
      run = Block{};
      run.is_chunk = false;
    };
    bool data_end = false;
    while (off < footer_at_ && !data_end) {
      const auto [op, len] = recordHeader(off, footer_at_);
      const std::uint64_t total = kRecordHeader + len;
      std::string buf;
      const std::string_view rec = readAt(off, total, buf, "record");
      Cursor r(rec.substr(kRecordHeader), at(off + kRecordHeader));
      if (op == kDataEnd) {
        const std::uint32_t want = r.u32("DataEnd data_section_crc");
        if (want != 0 && want != crc)
          bagFailAt(path(), off, "bad CRC: data section CRC is " + std::to_string(crc) + ", DataEnd says " + std::to_string(want));
        data_end = true;
        break;
      }
      crc = crc32(rec, crc);
      if (op != kMessage) flush();
      if (op == kSchema) {
        const Schema s = parseSchema(r);
        schemas_[s.id] = s;
      } else if (op == kChannel) {
        addChannel(parseChannel(r), off);
      } else if (op == kMessage) {
        const MessageHeader m = parseMessageHeader(r);
        countMessage(m.channel_id, off);
        if (run.length == 0) { run.offset = off; run.start_time = m.log_time; }
        run.start_time = std::min(run.start_time, m.log_time);
        run.length += total;
        run.channels.insert(m.channel_id);
        if (run.length > (std::uint64_t{16} << 20)) flush();
      } else if (op == kChunk) {
        Block b;
        b.offset = off;
        b.length = total;
        std::string storage;
        ChunkHeader h;
        scanChunkRecords(chunkRecords(rec, off, storage, &h), off, &b);
        b.start_time = h.start_time;
        blocks_.push_back(b);
      } else if (op == kHeader || op == kFooter || !knownOrPrivate(op)) {
        bagFailAt(path(), off, opcodeName(op) + " in the data section");
      }
      off += total;
    }
    flush();
    if (!data_end && off != footer_at_)
      bagFailAt(path(), off, "truncated data section: records overrun the Footer at byte " + std::to_string(footer_at_));
  }

  void countMessage(std::uint16_t channel, std::uint64_t off) {
    const auto it = channel_topic_.find(channel);
    if (it == channel_topic_.end())
      bagFailAt(path(), off, "Message on channel " + std::to_string(channel) + " before its Channel record");
    ++topics_[it->second].message_count;
  }

  /// Decompresses the Chunk record `rec` (at file offset `off`) into `records`, checking its CRC.
  ChunkHeader decodeChunk(std::string_view rec, std::uint64_t off, std::string& records) const {
    Cursor r(rec.substr(kRecordHeader), at(off + kRecordHeader));
    const ChunkHeader h = parseChunk(r);
    if (h.uncompressed_size > limits_.max_chunk_bytes)
      bagFailAt(path(), off, "Chunk uncompressed_size " + std::to_string(h.uncompressed_size) +
                                 " exceeds the reader's limit of " + std::to_string(limits_.max_chunk_bytes) + " bytes");
    decompressChunk(h.compression, h.records, h.uncompressed_size, records,
                    at(off + kRecordHeader + h.records_pos));
    if (h.uncompressed_crc != 0) {
      const std::uint32_t crc = crc32(records);
      if (crc != h.uncompressed_crc)
        bagFailAt(path(), off, "bad CRC: chunk records CRC is " + std::to_string(crc) + ", the Chunk says " +
                                   std::to_string(h.uncompressed_crc));
    }
    return h;
  }

  /// The records of the Chunk record `rec` (at file offset `off`), CRC checked: for an uncompressed
  /// chunk a view into `rec` (no copy), else decompressed into `storage`. *header: the chunk's header.
  std::string_view chunkRecords(std::string_view rec, std::uint64_t off, std::string& storage, ChunkHeader* header) const {
    Cursor r(rec.substr(kRecordHeader), at(off + kRecordHeader));
    const ChunkHeader h = parseChunk(r);
    if (header) *header = h;
    if (!h.compression.empty() || h.records.size() != h.uncompressed_size) {  // decodeChunk names a size mismatch
      decodeChunk(rec, off, storage);
      return storage;
    }
    if (h.uncompressed_crc != 0) {
      const std::uint32_t crc = crc32(h.records);
      if (crc != h.uncompressed_crc)
        bagFailAt(path(), off, "bad CRC: chunk records CRC is " + std::to_string(crc) + ", the Chunk says " +
                                   std::to_string(h.uncompressed_crc));
    }
    return h.records;
  }

  /// Linear scan of one chunk's records: channels, schemas, counts; the block's earliest time.
  void scanChunkRecords(std::string_view records, std::uint64_t chunk_off, Block* b) {
    Cursor c(records, ByteOrigin{path(), 0, static_cast<std::int64_t>(chunk_off)});
    bool first = true;
    while (!c.atEnd()) {
      const std::size_t pos = c.pos();
      const std::uint8_t op = c.u8("opcode");
      Cursor r = c.sub(c.u64("record length"), "chunk record");
      if (op == kSchema) {
        const Schema s = parseSchema(r);
        schemas_[s.id] = s;
      } else if (op == kChannel) {
        addChannel(parseChannel(r), chunk_off);
      } else if (op == kMessage) {
        const MessageHeader m = parseMessageHeader(r);
        countMessage(m.channel_id, chunk_off);
        b->start_time = first ? m.log_time : std::min(b->start_time, m.log_time);
        first = false;
        b->channels.insert(m.channel_id);
      } else if (op < 0x80) {
        c.failAt(pos, opcodeName(op) + " inside a Chunk (only Schema, Channel and Message belong there)");
      }
    }
  }

  /// load() of an uncompressed chunk without holding it (ReadLimits::message_slice_bytes > 0): its
  /// records are walked through a window; a message longer than the slice stays in the file as a
  /// body, a shorter one is copied. False, with `out` untouched, for a compressed chunk and for
  /// anything malformed: load() then reads the chunk whole and names the error as before.
  bool loadSliced(const Block& b, std::vector<PendingMessage>& out) const {
    const std::uint64_t slice = limits_.message_slice_bytes;
    if (b.offset >= footer_at_ || footer_at_ - b.offset < kRecordHeader + 40) return false;
    std::uint64_t records_at = 0, records_len = 0;
    std::uint32_t crc_want = 0;
    try {
      std::string hb;
      Cursor c(src_->read(b.offset, std::min<std::uint64_t>(footer_at_ - b.offset, 4096), hb, "Chunk"), at(b.offset));
      if (c.u8("opcode") != kChunk) return false;
      const std::uint64_t len = c.u64("record length");
      if (len > footer_at_ - b.offset - kRecordHeader || kRecordHeader + len > limits_.max_chunk_bytes) return false;
      c.u64("Chunk message_start_time");
      c.u64("Chunk message_end_time");
      const std::uint64_t uncompressed_size = c.u64("Chunk uncompressed_size");
      crc_want = c.u32("Chunk uncompressed_crc");
      if (!c.prefixed32("Chunk compression").empty()) return false;
      records_len = c.u64("Chunk records length");
      if (records_len != uncompressed_size || records_len > len - (c.pos() - kRecordHeader)) return false;
      records_at = b.offset + c.pos();
    } catch (const Error&) {
      return false;
    }
    const std::uint64_t window = std::max<std::uint64_t>(slice, 4096);
    if (crc_want != 0) {  // checked before any message is returned, as when the chunk is read whole
      std::string buf;
      std::uint32_t crc = 0;
      for (std::uint64_t o = 0; o < records_len; o += window)
        crc = crc32(src_->read(records_at + o, std::min(window, records_len - o), buf, "Chunk"), crc);
      if (crc != crc_want) return false;
    }
    SourceWindow w(*src_, records_at, records_at + records_len, window);
    const ByteOrigin origin{path(), 0, static_cast<std::int64_t>(b.offset)};
    constexpr std::uint64_t kMessageHeader = 2 + 4 + 8 + 8;
    std::vector<PendingMessage> got;
    std::string_view v;
    for (std::uint64_t pos = 0; pos < records_len;) {
      if (records_len - pos < kRecordHeader || !w.view(records_at + pos, kRecordHeader, &v)) return false;
      Cursor h(v, origin);
      const std::uint8_t op = h.u8("opcode");
      const std::uint64_t n = h.u64("record length");
      if (n > records_len - pos - kRecordHeader) return false;
      if (op == kMessage) {
        if (n < kMessageHeader || !w.view(records_at + pos + kRecordHeader, kMessageHeader, &v)) return false;
        Cursor r(v, origin);
        const MessageHeader m = parseMessageHeader(r);
        if (!channel_topic_.count(m.channel_id)) return false;
        if (selected_.count(m.channel_id)) {
          PendingMessage p;
          p.log_time_ns = static_cast<std::int64_t>(m.log_time);
          p.topic = channel_topic_.at(m.channel_id);
          const std::uint64_t data_pos = pos + kRecordHeader + kMessageHeader, data_n = n - kMessageHeader;
          p.origin = origin;
          p.origin.offset = data_pos;
          if (!takeMessageBytes(*src_, w, records_at + data_pos, data_n, slice, "Message data", p)) return false;
          got.push_back(std::move(p));
        }
      } else if (op != kSchema && op != kChannel && op < 0x80) {
        return false;
      }
      pos += kRecordHeader + n;
    }
    for (auto& p : got) out.push_back(std::move(p));
    return true;
  }

  /// Loads block `id` for the merger: the messages of the selected channels.
  void load(std::size_t id, std::vector<PendingMessage>& out) const {
    const Block& b = blocks_[id];
    if (b.is_chunk && limits_.message_slice_bytes > 0 && loadSliced(b, out)) return;
    auto buffer = std::make_shared<std::string>();
    std::string_view records;
    ByteOrigin origin = at(b.offset);
    if (b.is_chunk) {
      const auto [op, len] = recordHeader(b.offset, footer_at_);
      if (op != kChunk) bagFailAt(path(), b.offset, "the ChunkIndex points at " + opcodeName(op) + ", not a Chunk");
      auto raw = std::make_shared<std::string>();
      std::string_view rec = readAt(b.offset, kRecordHeader + len, *raw, "Chunk");
      if (rec.data() != raw->data()) raw->assign(rec.data(), rec.size());
      rec = *raw;
      records = chunkRecords(rec, b.offset, *buffer, nullptr);
      if (records.data() != buffer->data()) buffer = raw;  // uncompressed: the messages are views into the record
      origin = ByteOrigin{path(), 0, static_cast<std::int64_t>(b.offset)};
    } else {
      const std::string_view v = readAt(b.offset, b.length, *buffer, "Message records");
      if (v.data() != buffer->data()) buffer->assign(v.data(), v.size());
      records = *buffer;
    }
    Cursor c(records, origin);
    while (!c.atEnd()) {
      const std::size_t pos = c.pos();
      const std::uint8_t op = c.u8("opcode");
      Cursor r = c.sub(c.u64("record length"), "record");
      if (op == kMessage) {
        const MessageHeader m = parseMessageHeader(r);
        if (!selected_.count(m.channel_id)) {
          if (!channel_topic_.count(m.channel_id))
            c.failAt(pos, "Message on channel " + std::to_string(m.channel_id) + ", which no Channel record defines");
          continue;
        }
        PendingMessage p;
        p.log_time_ns = static_cast<std::int64_t>(m.log_time);
        p.topic = channel_topic_.at(m.channel_id);
        p.data = r.bytes(r.remaining(), "Message data");
        p.origin = origin;
        p.origin.offset += pos + kRecordHeader + r.pos() - p.data.size();
        p.buffer = buffer;
        out.push_back(std::move(p));
      } else if (op != kSchema && op != kChannel && op < 0x80) {
        c.failAt(pos, opcodeName(op) + " inside a Chunk (only Schema, Channel and Message belong there)");
      }
    }
  }

  std::unique_ptr<ByteSource> src_;
  ReadLimits limits_;
  std::uint64_t data_start_ = 0, footer_at_ = 0;
  bool indexed_ = false;
  std::vector<TopicInfo> topics_;
  std::map<std::uint16_t, std::size_t> channel_topic_;
  std::map<std::uint16_t, Schema> schemas_;
  std::vector<Block> blocks_;
  std::set<std::uint16_t> selected_;
  ChunkMerger merger_;
};

}  // namespace

std::unique_ptr<BagReader> openMcap(std::unique_ptr<ByteSource> source, const ReadLimits& limits) {
  return std::make_unique<McapReader>(std::move(source), limits);
}

}  // namespace rigcal::bag

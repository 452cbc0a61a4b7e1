// ROS 1 bag reader, format version 2.0 (http://wiki.ros.org/Bags/Format/2.0): the magic line
// "#ROSBAG V2.0\n", then records <header_len u32><header><data_len u32><data>, a header being
// fields <field_len u32><name>=<value>; `op` names the record: 0x03 bag header (index_pos,
// conn_count, chunk_count), 0x05 chunk (compression none / bz2 / lz4, size), 0x07 connection
// (conn, topic; data: a header with type, md5sum, message_definition), 0x02 message data (conn,
// time), 0x04 index data, 0x06 chunk info (chunk_pos, start_time, end_time, count; data: count
// (conn, count) pairs). Times are (sec u32, nsec u32). A bag with an index section is opened
// from it; a bag without one (index_pos 0, never closed) is scanned once, a chunk at a time.
#include <algorithm>
#include <map>
#include <set>

#include "bag_fail.h"
#include "chunk_merger.h"
#include "cursor.h"
#include "decompress.h"
#include "readers.h"
#include "rigcal/core/error.h"

namespace rigcal::bag {

namespace {

constexpr std::string_view kMagic = "#ROSBAG V2.0\n";
enum Op : std::uint8_t { kMsgData = 0x02, kBagHeader = 0x03, kIndexData = 0x04, kChunk = 0x05, kChunkInfo = 0x06, kConnection = 0x07 };

/// A record's header fields by name.
using Fields = std::map<std::string, std::string_view, std::less<>>;

Fields parseFields(Cursor& c) {
  Fields f;
  while (!c.atEnd()) {
    const std::size_t pos = c.pos();
    const std::string_view field = c.prefixed32("header field");
    const std::size_t eq = field.find('=');
    if (eq == std::string_view::npos) c.failAt(pos, "header field without '=': not a ROS 1 bag record");
    f[std::string(field.substr(0, eq))] = field.substr(eq + 1);
  }
  return f;
}

template <class T>
T fieldAs(const Fields& f, const char* name, const Cursor& c) {
  const auto it = f.find(name);
  if (it == f.end()) c.failAt(0, std::string("record header lacks the field '") + name + "'");
  if (it->second.size() != sizeof(T))
    c.failAt(0, std::string("header field '") + name + "' has " + std::to_string(it->second.size()) +
                    " bytes, expected " + std::to_string(sizeof(T)));
  T v;
  std::memcpy(&v, it->second.data(), sizeof(T));
  return v;
}

std::int64_t rosTime(std::uint64_t packed) {
  return static_cast<std::int64_t>(packed & 0xFFFFFFFFu) * 1000000000 + static_cast<std::int64_t>(packed >> 32);
}

std::string opName(std::uint8_t op) { return "op 0x" + std::string(1, "0123456789ABCDEF"[op >> 4]) + "0123456789ABCDEF"[op & 15]; }

/// One record parsed from a buffer: its op, header fields, data and their offsets.
struct Record {
  std::uint8_t op = 0;
  Fields fields;
  std::string_view data;
  std::size_t pos = 0, data_pos = 0;
};

Record nextRecord(Cursor& c) {
  Record r;
  r.pos = c.pos();
  Cursor h = c.sub(c.u32("record header_len"), "record header");
  r.fields = parseFields(h);
  r.op = fieldAs<std::uint8_t>(r.fields, "op", h);
  const std::uint32_t n = c.u32("record data_len");
  r.data_pos = c.pos();
  r.data = c.bytes(n, "record data");
  return r;
}

struct Block {
  std::uint64_t offset = 0;
  std::int64_t start_time = 0;
  std::set<std::uint32_t> conns;
};

class Ros1Reader final : public BagReader {
 public:
  Ros1Reader(std::unique_ptr<ByteSource> src, const ReadLimits& limits) : src_(std::move(src)), limits_(limits) { open(); }
  const std::string& path() const override { return src_->name(); }
  std::string formatName() const override { return "ros1"; }
  bool indexed() const override { return indexed_; }
  const std::vector<TopicInfo>& topics() const override { return topics_; }

  void select(const std::vector<std::size_t>& topics) override {
    selected_.clear();
    for (const auto& [conn, t] : conn_topic_)
      if (std::find(topics.begin(), topics.end(), t) != topics.end()) selected_.insert(conn);
    std::vector<BlockRef> refs;
    for (std::size_t i = 0; i < blocks_.size(); ++i) {
      const auto& b = blocks_[i];
      if (std::any_of(b.conns.begin(), b.conns.end(), [&](std::uint32_t c) { return selected_.count(c) > 0; }))
        refs.push_back({b.start_time, i});
    }
    merger_.reset(std::move(refs), [this](std::size_t id, std::vector<PendingMessage>& out) { load(id, out); });
  }
  bool next(BagMessage& out) override { return merger_.next(out); }
  std::size_t peakChunksInMemory() const override { return merger_.peakResidentBlocks(); }

 private:
  ByteOrigin at(std::uint64_t off) const { return ByteOrigin{path(), off, -1}; }

  /// Reads the whole record at file offset `off` into `buf`; returns its length.
  std::uint64_t readRecord(std::uint64_t off, std::string& buf, Record& rec) const {
    std::string tmp;
    Cursor h(src_->read(off, 4, tmp, "record header_len"), at(off));
    const std::uint64_t hl = h.u32("record header_len");
    check(off, hl);
    Cursor d(src_->read(off + 4 + hl, 4, tmp, "record data_len"), at(off + 4 + hl));
    const std::uint64_t dl = d.u32("record data_len");
    check(off, dl);
    const std::uint64_t total = 8 + hl + dl;
    const std::string_view v = src_->read(off, total, buf, "record");
    if (v.data() != buf.data()) buf.assign(v.data(), v.size());
    Cursor c(buf, at(off));
    rec = nextRecord(c);
    return total;
  }
  void check(std::uint64_t off, std::uint64_t n) const {
    if (n > limits_.max_chunk_bytes)
      bagFailAt(path(), off, "record of " + std::to_string(n) + " bytes exceeds the reader's limit of " +
                                 std::to_string(limits_.max_chunk_bytes) + " bytes (corrupt length?)");
  }

  void open() {
    std::string buf;
    const std::uint64_t size = src_->size();
    if (src_->read(0, std::min<std::uint64_t>(size, kMagic.size()), buf, "magic") != kMagic)
      bagFailAt(path(), 0, "wrong magic: not a ROS 1 bag v2.0 (expected the line '#ROSBAG V2.0')");
    Record hdr;
    const std::uint64_t first = kMagic.size();
    const std::uint64_t hdr_len = readRecord(first, buf, hdr);
    if (hdr.op != kBagHeader) bagFailAt(path(), first, "the first record is " + opName(hdr.op) + ", expected the bag header (op 0x03)");
    Cursor hc(buf, at(first));
    const auto index_pos = fieldAs<std::uint64_t>(hdr.fields, "index_pos", hc);
    if (index_pos != 0) {
      if (index_pos < first + hdr_len || index_pos > size)
        bagFailAt(path(), first, "bag header index_pos " + std::to_string(index_pos) + " lies outside the file (" +
                                     std::to_string(size) + " bytes): truncated file?");
      readIndex(index_pos);
      indexed_ = true;
    } else {
      scanLinear(first + hdr_len, size);
    }
  }

  void addConnection(const Record& r, std::uint64_t off) {
    Cursor hc(r.data, at(off));
    const auto conn = fieldAs<std::uint32_t>(r.fields, "conn", hc);
    const auto topic_it = r.fields.find("topic");
    if (topic_it == r.fields.end()) bagFailAt(path(), off, "connection record lacks 'topic'");
    Cursor dc(r.data, at(off));
    const Fields def = parseFields(dc);
    const auto type_it = def.find("type");
    const std::string topic(topic_it->second);
    const std::string type = type_it == def.end() ? std::string() : std::string(type_it->second);
    std::size_t t = topics_.size();
    for (std::size_t i = 0; i < topics_.size(); ++i)
      if (topics_[i].name == topic) t = i;
    if (t == topics_.size()) topics_.push_back({topic, type, "ros1", 0});
    else if (topics_[t].type != type)
      bagFailAt(path(), off, "topic '" + topic + "' is recorded as both " + topics_[t].type + " and " + type);
    conn_topic_[conn] = t;
  }

  void readIndex(std::uint64_t off) {
    const std::uint64_t size = src_->size();
    std::string buf;
    while (off < size) {
      Record r;
      const std::uint64_t n = readRecord(off, buf, r);
      Cursor hc(buf, at(off));
      if (r.op == kConnection) {
        addConnection(r, off);
      } else if (r.op == kChunkInfo) {
        if (fieldAs<std::uint32_t>(r.fields, "ver", hc) != 1) bagFailAt(path(), off, "chunk info version is not 1");
        Block b;
        b.offset = fieldAs<std::uint64_t>(r.fields, "chunk_pos", hc);
        b.start_time = rosTime(fieldAs<std::uint64_t>(r.fields, "start_time", hc));
        Cursor d(r.data, at(off + r.data_pos));
        const auto count = fieldAs<std::uint32_t>(r.fields, "count", hc);
        for (std::uint32_t i = 0; i < count; ++i) {
          const std::uint32_t conn = d.u32("chunk info conn");
          const std::uint32_t k = d.u32("chunk info count");
          const auto it = conn_topic_.find(conn);
          if (it == conn_topic_.end()) d.fail("chunk info names connection " + std::to_string(conn) + ", which no connection record defines");
          topics_[it->second].message_count += k;
          b.conns.insert(conn);
        }
        if (b.offset >= size) bagFailAt(path(), off, "chunk info chunk_pos " + std::to_string(b.offset) + " lies past the end of the file");
        blocks_.push_back(b);
      } else {
        bagFailAt(path(), off, "unexpected " + opName(r.op) + " in the index section (expected connection or chunk info records)");
      }
      off += n;
    }
  }

  void scanLinear(std::uint64_t off, std::uint64_t size) {
    std::string buf, storage;
    while (off < size) {
      Record r;
      const std::uint64_t n = readRecord(off, buf, r);
      if (r.op == kChunk) {
        Block b;
        b.offset = off;
        const std::string_view chunk = decodeChunk(r, buf, off, storage);
        Cursor c(chunk, ByteOrigin{path(), 0, static_cast<std::int64_t>(off)});
        bool first = true;
        while (!c.atEnd()) {
          const Record m = nextRecord(c);
          if (m.op == kConnection) {
            addConnection(m, off);
          } else if (m.op == kMsgData) {
            Cursor mc(chunk, ByteOrigin{path(), m.pos, static_cast<std::int64_t>(off)});
            const auto conn = fieldAs<std::uint32_t>(m.fields, "conn", mc);
            const auto it = conn_topic_.find(conn);
            if (it == conn_topic_.end()) mc.fail("message on connection " + std::to_string(conn) + " before its connection record");
            ++topics_[it->second].message_count;
            const std::int64_t t = rosTime(fieldAs<std::uint64_t>(m.fields, "time", mc));
            b.start_time = first ? t : std::min(b.start_time, t);
            first = false;
            b.conns.insert(conn);
          } else {
            c.failAt(m.pos, "unexpected " + opName(m.op) + " inside a chunk (expected connection or message data)");
          }
        }
        blocks_.push_back(b);
      } else if (r.op == kConnection) {
        addConnection(r, off);
      } else if (r.op != kIndexData && r.op != kChunkInfo) {
        bagFailAt(path(), off, "unexpected " + opName(r.op) + " in the chunk section");
      }
      off += n;
    }
  }

  /// The chunk's records: for an uncompressed chunk a view of r.data (no copy), else decompressed
  /// into `out`.
  std::string_view decodeChunk(const Record& r, const std::string& buf, std::uint64_t off, std::string& out) const {
    Cursor hc(buf, at(off));
    const auto cit = r.fields.find("compression");
    if (cit == r.fields.end()) bagFailAt(path(), off, "chunk record lacks 'compression'");
    const auto size = fieldAs<std::uint32_t>(r.fields, "size", hc);
    check(off, size);
    if (cit->second == "none" && r.data.size() == size) return r.data;
    decompressChunk(cit->second, r.data, size, out, at(off + r.data_pos));  // names a size mismatch
    return out;
  }

  /// load() of an uncompressed chunk without holding it (ReadLimits::message_slice_bytes > 0): its
  /// records are walked through a window; a message longer than the slice stays in the file as a
  /// body, a shorter one is copied. False, with `out` untouched, for a compressed chunk and for
  /// anything malformed: load() then reads the chunk whole and names the error as before.
  bool loadSliced(const Block& b, std::vector<PendingMessage>& out) const {
    const std::uint64_t slice = limits_.message_slice_bytes, size = src_->size();
    std::uint64_t data_at = 0, data_len = 0;
    try {
      std::string tmp;
      if (b.offset > size || size - b.offset < 8) return false;
      const std::uint64_t hl = Cursor(src_->read(b.offset, 4, tmp, "record header_len"), at(b.offset)).u32("header_len");
      if (hl > limits_.max_chunk_bytes || hl > size - b.offset - 8) return false;
      std::string header(src_->read(b.offset + 4, hl, tmp, "record header"));
      const std::uint64_t dl =
          Cursor(src_->read(b.offset + 4 + hl, 4, tmp, "record data_len"), at(b.offset)).u32("data_len");
      if (dl > limits_.max_chunk_bytes || dl > size - b.offset - 8 - hl) return false;
      Cursor hc(header, at(b.offset + 4));
      const Fields f = parseFields(hc);
      if (fieldAs<std::uint8_t>(f, "op", hc) != kChunk) return false;
      const auto cit = f.find("compression");
      if (cit == f.end() || cit->second != "none" || fieldAs<std::uint32_t>(f, "size", hc) != dl) return false;
      data_at = b.offset + 8 + hl;
      data_len = dl;
    } catch (const Error&) {
      return false;
    }
    SourceWindow w(*src_, data_at, data_at + data_len, std::max<std::uint64_t>(slice, 4096));
    std::vector<PendingMessage> got;
    std::string_view v;
    try {
      for (std::uint64_t pos = 0; pos < data_len;) {
        if (data_len - pos < 8 || !w.view(data_at + pos, 4, &v)) return false;
        const std::uint64_t hl = Cursor(v, at(data_at + pos)).u32("header_len");
        if (hl > data_len - pos - 8 || !w.view(data_at + pos + 4, hl, &v)) return false;
        const std::string header(v);
        if (!w.view(data_at + pos + 4 + hl, 4, &v)) return false;
        const std::uint64_t dl = Cursor(v, at(data_at + pos)).u32("data_len");
        if (dl > data_len - pos - 8 - hl) return false;
        const std::uint64_t data_pos = pos + 8 + hl;
        Cursor hc(header, at(data_at + pos + 4));
        const Fields f = parseFields(hc);
        const std::uint8_t op = fieldAs<std::uint8_t>(f, "op", hc);
        if (op == kMsgData) {
          const auto conn = fieldAs<std::uint32_t>(f, "conn", hc);
          if (selected_.count(conn)) {
            PendingMessage p;
            p.log_time_ns = rosTime(fieldAs<std::uint64_t>(f, "time", hc));
            p.topic = conn_topic_.at(conn);
            p.origin = ByteOrigin{path(), data_pos, static_cast<std::int64_t>(b.offset)};
            if (!takeMessageBytes(*src_, w, data_at + data_pos, dl, slice, "message data", p)) return false;
            got.push_back(std::move(p));
          }
        } else if (op != kConnection) {
          return false;
        }
        pos = data_pos + dl;
      }
    } catch (const Error&) {
      return false;
    }
    for (auto& p : got) out.push_back(std::move(p));
    return true;
  }

  void load(std::size_t id, std::vector<PendingMessage>& out) const {
    const Block& b = blocks_[id];
    if (limits_.message_slice_bytes > 0 && loadSliced(b, out)) return;
    std::string raw;
    Record r;
    readRecord(b.offset, raw, r);
    if (r.op != kChunk) bagFailAt(path(), b.offset, "the chunk info points at " + opName(r.op) + ", not a chunk record");
    auto buffer = std::make_shared<std::string>();
    if (const std::string_view v = decodeChunk(r, raw, b.offset, *buffer); v.data() != buffer->data()) buffer->assign(v);
    const ByteOrigin origin{path(), 0, static_cast<std::int64_t>(b.offset)};
    Cursor c(*buffer, origin);
    while (!c.atEnd()) {
      const Record m = nextRecord(c);
      if (m.op == kConnection) continue;
      if (m.op != kMsgData) c.failAt(m.pos, "unexpected " + opName(m.op) + " inside a chunk (expected connection or message data)");
      Cursor mc(*buffer, ByteOrigin{path(), m.pos, origin.chunk});
      const auto conn = fieldAs<std::uint32_t>(m.fields, "conn", mc);
      if (!selected_.count(conn)) continue;
      PendingMessage p;
      p.log_time_ns = rosTime(fieldAs<std::uint64_t>(m.fields, "time", mc));
      p.topic = conn_topic_.at(conn);
      p.data = m.data;
      p.origin = origin;
      p.origin.offset = m.data_pos;
      p.buffer = buffer;
      out.push_back(std::move(p));
    }
  }

  std::unique_ptr<ByteSource> src_;
  ReadLimits limits_;
  bool indexed_ = false;
  std::vector<TopicInfo> topics_;
  std::map<std::uint32_t, std::size_t> conn_topic_;
  std::vector<Block> blocks_;
  std::set<std::uint32_t> selected_;
  ChunkMerger merger_;
};

}  // namespace

std::unique_ptr<BagReader> openRos1(std::unique_ptr<ByteSource> source, const ReadLimits& limits) {
  return std::make_unique<Ros1Reader>(std::move(source), limits);
}

}  // namespace rigcal::bag

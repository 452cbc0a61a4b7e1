// Bag writers for the read benchmark only (read_throughput.h). Written from the public
// specifications the readers cite: MCAP Format Specification v0 (https://mcap.dev/spec), ROS 1 bag
// v2.0 (http://wiki.ros.org/Bags/Format/2.0), the rosbag2 sqlite3 storage schema; messages are
// sensor_msgs/PointCloud2 in ROS 2 CDR (little-endian, XCDR1 alignment) or ROS 1 serialisation.
// No CRCs (0 = not set), no index or summary: the readers scan such files once. Compressed chunks
// are whole zstd frames (RFC 8878), LZ4 frames (MCAP "lz4" and ROS 1 "lz4", the roslz4 stream) or
// bzip2 streams (ROS 1 "bz2"), from libzstd, liblz4 and libbz2.
#include <bzlib.h>
#include <lz4frame.h>
#include <sqlite3.h>
#include <zstd.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "rigcal/bench/read_throughput.h"

namespace rigcal::bench {

namespace {

using Bytes = std::string;
constexpr const char* kTopic = "/lidar/points";

template <typename T>
void put(Bytes& b, T v) {
  char c[sizeof(T)];
  std::memcpy(c, &v, sizeof(T));  // little-endian host (x86-64, aarch64)
  b.append(c, sizeof(T));
}

// ROS 2 CDR writer: primitives aligned to their size from the start of the payload.
struct Cdr {
  Bytes b = std::string("\x00\x01\x00\x00", 4);  // encapsulation CDR_LE, options 0
  void align(std::size_t n) {
    while ((b.size() - 4) % n) b.push_back('\0');
  }
  template <typename T>
  void prim(T v) {
    align(sizeof(T));
    put(b, v);
  }
  void str(const std::string& s) {
    prim<std::uint32_t>(static_cast<std::uint32_t>(s.size() + 1));
    b += s;
    b.push_back('\0');
  }
};

struct Field {
  const char* name;
  std::uint32_t offset;
};
constexpr Field kFields[] = {{"x", 0}, {"y", 4}, {"z", 8}, {"intensity", 12}, {"time", 16}};
constexpr std::uint32_t kStep = 20;
constexpr std::uint8_t kFloat32 = 7;

Bytes pointData(const Scan& s) {
  Bytes d(s.size() * kStep, '\0');
  for (std::size_t i = 0; i < s.size(); ++i) {
    const float v[5] = {s.points(0, static_cast<Eigen::Index>(i)), s.points(1, static_cast<Eigen::Index>(i)),
                        s.points(2, static_cast<Eigen::Index>(i)), s.intensity.empty() ? 0.f : s.intensity[i],
                        s.time_s.empty() ? 0.f : s.time_s[i]};
    std::memcpy(&d[i * kStep], v, sizeof v);
  }
  return d;
}

Bytes cdrCloud(const Scan& s) {
  Cdr c;
  c.prim<std::int32_t>(static_cast<std::int32_t>(s.stamp_ns / 1'000'000'000));
  c.prim<std::uint32_t>(static_cast<std::uint32_t>(s.stamp_ns % 1'000'000'000));
  c.str("lidar");
  c.prim<std::uint32_t>(1);
  c.prim<std::uint32_t>(static_cast<std::uint32_t>(s.size()));
  c.prim<std::uint32_t>(5);
  for (const Field& f : kFields) {
    c.str(f.name);
    c.prim<std::uint32_t>(f.offset);
    c.prim<std::uint8_t>(kFloat32);
    c.prim<std::uint32_t>(1);
  }
  c.prim<std::uint8_t>(0);  // is_bigendian
  c.prim<std::uint32_t>(kStep);
  c.prim<std::uint32_t>(static_cast<std::uint32_t>(kStep * s.size()));
  const Bytes d = pointData(s);
  c.prim<std::uint32_t>(static_cast<std::uint32_t>(d.size()));
  c.b += d;
  c.prim<std::uint8_t>(1);  // is_dense
  return c.b;
}

void rosStr(Bytes& b, const std::string& s) {
  put<std::uint32_t>(b, static_cast<std::uint32_t>(s.size()));
  b += s;
}

Bytes ros1Cloud(const Scan& s) {
  Bytes b;
  put<std::uint32_t>(b, 0);  // seq
  put<std::uint32_t>(b, static_cast<std::uint32_t>(s.stamp_ns / 1'000'000'000));
  put<std::uint32_t>(b, static_cast<std::uint32_t>(s.stamp_ns % 1'000'000'000));
  rosStr(b, "lidar");
  put<std::uint32_t>(b, 1);
  put<std::uint32_t>(b, static_cast<std::uint32_t>(s.size()));
  put<std::uint32_t>(b, 5);
  for (const Field& f : kFields) {
    rosStr(b, f.name);
    put<std::uint32_t>(b, f.offset);
    put<std::uint8_t>(b, kFloat32);
    put<std::uint32_t>(b, 1);
  }
  put<std::uint8_t>(b, 0);
  put<std::uint32_t>(b, kStep);
  put<std::uint32_t>(b, static_cast<std::uint32_t>(kStep * s.size()));
  const Bytes d = pointData(s);
  put<std::uint32_t>(b, static_cast<std::uint32_t>(d.size()));
  b += d;
  put<std::uint8_t>(b, 1);
  return b;
}

std::string writeFile(const std::string& path, const Bytes& bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return f ? "" : path + ": cannot write";
}

// `in` compressed as `how` ("zstd", "lz4" or "bz2"); false on a library error.
bool compress(const std::string& how, const Bytes& in, Bytes* out) {
  if (how == "zstd") {
    out->resize(ZSTD_compressBound(in.size()));
    const std::size_t n = ZSTD_compress(out->data(), out->size(), in.data(), in.size(), 3);
    if (ZSTD_isError(n)) return false;
    out->resize(n);
    return true;
  }
  if (how == "lz4") {
    out->resize(LZ4F_compressFrameBound(in.size(), nullptr));
    const std::size_t n = LZ4F_compressFrame(out->data(), out->size(), in.data(), in.size(), nullptr);
    if (LZ4F_isError(n)) return false;
    out->resize(n);
    return true;
  }
  if (how == "bz2") {
    unsigned int n = static_cast<unsigned int>(in.size() + in.size() / 100 + 601);  // libbz2's documented bound
    out->resize(n);
    if (BZ2_bzBuffToBuffCompress(out->data(), &n, const_cast<char*>(in.data()), static_cast<unsigned int>(in.size()),
                                 9, 0, 0) != BZ_OK)
      return false;
    out->resize(n);
    return true;
  }
  return false;
}

// ---- MCAP ----

void mcapRecord(Bytes& out, std::uint8_t op, const Bytes& content) {
  put(out, op);
  put<std::uint64_t>(out, content.size());
  out += content;
}
void mcapStr(Bytes& b, const std::string& s) {
  put<std::uint32_t>(b, static_cast<std::uint32_t>(s.size()));
  b += s;
}

// ---- ROS 1 ----

Bytes ros1Header(const std::vector<std::pair<std::string, Bytes>>& fields) {
  Bytes h;
  for (const auto& [k, v] : fields) {
    put<std::uint32_t>(h, static_cast<std::uint32_t>(k.size() + 1 + v.size()));
    h += k + "=" + v;
  }
  return h;
}
void ros1Record(Bytes& out, const Bytes& header, const Bytes& data) {
  put<std::uint32_t>(out, static_cast<std::uint32_t>(header.size()));
  out += header;
  put<std::uint32_t>(out, static_cast<std::uint32_t>(data.size()));
  out += data;
}
template <typename T>
Bytes le(T v) {
  Bytes b;
  put(b, v);
  return b;
}

}  // namespace

std::string writeBenchMcap(const std::string& path, const std::vector<Scan>& scans, const std::string& compression) {
  Bytes out = "\x89MCAP0\r\n";
  Bytes header;
  mcapStr(header, "ros2");
  mcapStr(header, "rigcal bench");
  mcapRecord(out, 0x01, header);
  Bytes schema;
  put<std::uint16_t>(schema, 1);
  mcapStr(schema, "sensor_msgs/msg/PointCloud2");
  mcapStr(schema, "ros2msg");
  mcapStr(schema, "");
  Bytes channel;
  put<std::uint16_t>(channel, 1);
  put<std::uint16_t>(channel, 1);
  mcapStr(channel, kTopic);
  mcapStr(channel, "cdr");
  put<std::uint32_t>(channel, 0);  // metadata: empty map
  // One chunk per scan (the schema and channel in the first).
  for (std::size_t i = 0; i < scans.size(); ++i) {
    Bytes records;
    if (i == 0) {
      mcapRecord(records, 0x03, schema);
      mcapRecord(records, 0x04, channel);
    }
    Bytes msg;
    put<std::uint16_t>(msg, 1);
    put<std::uint32_t>(msg, static_cast<std::uint32_t>(i));
    put<std::uint64_t>(msg, static_cast<std::uint64_t>(scans[i].stamp_ns));
    put<std::uint64_t>(msg, static_cast<std::uint64_t>(scans[i].stamp_ns));
    msg += cdrCloud(scans[i]);
    mcapRecord(records, 0x05, msg);
    Bytes packed;
    if (!compression.empty() && !compress(compression, records, &packed))
      return path + ": cannot compress a chunk as " + compression;
    const Bytes& stored = compression.empty() ? records : packed;
    Bytes chunk;
    put<std::uint64_t>(chunk, static_cast<std::uint64_t>(scans[i].stamp_ns));
    put<std::uint64_t>(chunk, static_cast<std::uint64_t>(scans[i].stamp_ns));
    put<std::uint64_t>(chunk, records.size());
    put<std::uint32_t>(chunk, 0);  // uncompressed CRC not set
    mcapStr(chunk, compression);
    put<std::uint64_t>(chunk, stored.size());
    chunk += stored;
    mcapRecord(out, 0x06, chunk);
  }
  mcapRecord(out, 0x0F, le<std::uint32_t>(0));  // DataEnd, CRC not set
  Bytes footer;
  put<std::uint64_t>(footer, 0);
  put<std::uint64_t>(footer, 0);
  put<std::uint32_t>(footer, 0);
  mcapRecord(out, 0x02, footer);
  out += "\x89MCAP0\r\n";
  return writeFile(path, out);
}

std::string writeBenchRos1(const std::string& path, const std::vector<Scan>& scans, const std::string& compression) {
  Bytes out = "#ROSBAG V2.0\n";
  // Bag header record padded to 4096 bytes; index_pos 0: no index (the reader scans the chunks).
  const Bytes bag_header = ros1Header({{"op", le<std::uint8_t>(0x03)},
                                       {"index_pos", le<std::uint64_t>(0)},
                                       {"conn_count", le<std::uint32_t>(1)},
                                       {"chunk_count", le<std::uint32_t>(static_cast<std::uint32_t>(scans.size()))}});
  ros1Record(out, bag_header, Bytes(4096 - bag_header.size() - 8, ' '));
  const Bytes conn_data = ros1Header({{"topic", kTopic},
                                      {"type", "sensor_msgs/PointCloud2"},
                                      {"md5sum", "1158d486dd51d683ce2f1be655c3c181"},
                                      {"message_definition", ""}});
  for (std::size_t i = 0; i < scans.size(); ++i) {
    Bytes inner;
    if (i == 0)
      ros1Record(inner, ros1Header({{"op", le<std::uint8_t>(0x07)}, {"conn", le<std::uint32_t>(0)}, {"topic", kTopic}}),
                 conn_data);
    Bytes time;
    put<std::uint32_t>(time, static_cast<std::uint32_t>(scans[i].stamp_ns / 1'000'000'000));
    put<std::uint32_t>(time, static_cast<std::uint32_t>(scans[i].stamp_ns % 1'000'000'000));
    ros1Record(inner, ros1Header({{"op", le<std::uint8_t>(0x02)}, {"conn", le<std::uint32_t>(0)}, {"time", time}}),
               ros1Cloud(scans[i]));
    Bytes packed;
    if (compression != "none" && !compress(compression, inner, &packed))
      return path + ": cannot compress a chunk as " + compression;
    ros1Record(out,
               ros1Header({{"op", le<std::uint8_t>(0x05)},
                           {"compression", compression},
                           {"size", le<std::uint32_t>(static_cast<std::uint32_t>(inner.size()))}}),
               compression == "none" ? inner : packed);
  }
  return writeFile(path, out);
}

std::string writeBenchRosbag2(const std::string& path, const std::vector<Scan>& scans) {
  std::remove(path.c_str());
  sqlite3* db = nullptr;
  if (sqlite3_open(path.c_str(), &db) != SQLITE_OK) {
    sqlite3_close(db);
    return path + ": cannot create the database";
  }
  std::string error;
  auto exec = [&](const char* sql) {
    char* msg = nullptr;
    if (error.empty() && sqlite3_exec(db, sql, nullptr, nullptr, &msg) != SQLITE_OK)
      error = path + ": " + (msg ? msg : "sqlite error");
    sqlite3_free(msg);
  };
  exec("CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
       "serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);"
       "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL, "
       "data BLOB NOT NULL);"
       "CREATE INDEX timestamp_idx ON messages (timestamp ASC);"
       "INSERT INTO topics VALUES (1, '/lidar/points', 'sensor_msgs/msg/PointCloud2', 'cdr', '');"
       "BEGIN;");
  sqlite3_stmt* st = nullptr;
  if (error.empty() &&
      sqlite3_prepare_v2(db, "INSERT INTO messages(topic_id, timestamp, data) VALUES (1, ?, ?)", -1, &st, nullptr) !=
          SQLITE_OK)
    error = path + ": " + sqlite3_errmsg(db);
  for (std::size_t i = 0; error.empty() && i < scans.size(); ++i) {
    const Bytes msg = cdrCloud(scans[i]);
    sqlite3_bind_int64(st, 1, scans[i].stamp_ns);
    sqlite3_bind_blob(st, 2, msg.data(), static_cast<int>(msg.size()), SQLITE_TRANSIENT);
    if (sqlite3_step(st) != SQLITE_DONE) error = path + ": " + sqlite3_errmsg(db);
    sqlite3_reset(st);
  }
  sqlite3_finalize(st);
  exec("COMMIT;");
  sqlite3_close(db);
  return error;
}

}  // namespace rigcal::bench

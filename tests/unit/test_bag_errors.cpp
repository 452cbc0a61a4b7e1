// Malformed bags: each gives its named rigcal::Error (kData) naming the file and the byte offset.
// The inputs are the Python-written fixtures (tests/fixtures/write_bags.py) with bytes changed here.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>

#include "rigcal/core/error.h"
#include "rigcal/io/bag/bag_reader.h"
#include "rigcal/io/bag/bag_scans.h"
#include "rigcal/io/bag/scan_decoder.h"
#include "support/bag_fixtures.h"

using namespace rigcal;
using rigcal::test::fileBytes;

namespace {

struct Rec {
  std::uint8_t op;
  std::uint64_t off, len;
};

std::uint64_t le64(const std::string& b, std::uint64_t at) {
  std::uint64_t v;
  std::memcpy(&v, b.data() + at, 8);
  return v;
}

/// The top-level MCAP records from the Header to the Footer.
std::vector<Rec> mcapRecords(const std::string& b) {
  std::vector<Rec> out;
  std::uint64_t off = 8;
  while (off + 9 <= b.size()) {
    const Rec r{static_cast<std::uint8_t>(b[off]), off, le64(b, off + 1)};
    out.push_back(r);
    if (r.op == 0x02) break;
    off += 9 + r.len;
  }
  return out;
}

Rec firstChunk(const std::string& b) {
  for (const Rec& r : mcapRecords(b))
    if (r.op == 0x06) return r;
  ADD_FAILURE() << "no chunk";
  return {};
}

class BagErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = rigcal::test::bagFixtureDir();
    ASSERT_FALSE(dir_.empty());
  }
  std::string bytes(const char* name) const { return fileBytes(dir_ + "/" + name); }
  /// Writes `b` as a malformed copy named after the test; returns its path.
  std::string write(const std::string& b, const char* ext) const {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const std::string p = dir_ + "/malformed_" + info->name() + ext;
    std::ofstream(p, std::ios::binary) << b;
    return p;
  }
  /// Runs f, which must throw a kData Error whose message holds `file` and every phrase.
  static void expectError(const std::function<void()>& f, const std::string& file, std::vector<std::string> phrases) {
    try {
      f();
      ADD_FAILURE() << "no error; expected: " << phrases.front();
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_EQ(e.kind(), ErrorKind::kData) << what;
      EXPECT_EQ(what.rfind(file, 0), 0u) << "the message should start with the file: " << what;
      for (const auto& p : phrases) EXPECT_NE(what.find(p), std::string::npos) << "'" << p << "' not in: " << what;
    }
  }
  /// Opens `path` and reads every topic to the end.
  static void readAll(const std::string& path) {
    const auto bag = bag::openBag(path);
    std::vector<std::size_t> all(bag->topics().size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
    bag->select(all);
    bag::BagMessage m;
    while (bag->next(m)) {
    }
  }
  static void readTopic(const std::string& path, const std::string& topic) {
    bag::readBagScans({path}, {{topic, {}}});
  }
  std::string dir_;
};

}  // namespace

TEST_F(BagErrors, McapWrongMagic) {
  std::string b = bytes("cdr_zstd.mcap");
  b[1] = 'X';
  const std::string p = write(b, ".mcap");
  expectError([&] { readAll(p); }, p, {"at byte 0", "wrong magic"});
}

TEST_F(BagErrors, McapTruncatedFile) {
  std::string b = bytes("cdr_zstd.mcap");
  b.resize(b.size() / 2);
  const std::string p = write(b, ".mcap");
  expectError([&] { readAll(p); }, p, {"at byte " + std::to_string(b.size() - 8), "truncated file"});
}

TEST_F(BagErrors, McapTruncatedRecord) {
  std::string b = bytes("cdr_zstd_nosummary.mcap");
  const Rec c = firstChunk(b);
  const std::uint64_t len = c.len + 1000000;
  std::memcpy(&b[c.off + 1], &len, 8);
  const std::string p = write(b, ".mcap");
  expectError([&] { readAll(p); }, p, {"at byte " + std::to_string(c.off), "truncated record: Chunk (0x06)"});
}

TEST_F(BagErrors, McapBadChunkCrc) {
  std::string b = bytes("cdr_none.mcap");
  const Rec c = firstChunk(b);
  b[c.off + 9 + c.len - 1] ^= 0x01;  // the last byte of the chunk's (uncompressed) records
  const std::string p = write(b, ".mcap");
  expectError([&] { readAll(p); }, p, {"at byte " + std::to_string(c.off), "bad CRC: chunk records CRC"});
}

TEST_F(BagErrors, McapBadSummaryCrc) {
  std::string b = bytes("cdr_zstd.mcap");
  const std::uint64_t summary = le64(b, b.size() - 8 - 20);
  b[summary + 20] ^= 0x20;
  const std::string p = write(b, ".mcap");
  expectError([&] { readAll(p); }, p, {"at byte " + std::to_string(summary), "bad CRC: summary section"});
}

TEST_F(BagErrors, McapBadDataSectionCrc) {
  std::string b = bytes("cdr_zstd_nosummary.mcap");
  const Rec c = firstChunk(b);
  b[c.off + 9 + 8] ^= 0x01;  // message_end_time: read by no one, covered only by the DataEnd CRC
  std::uint64_t data_end = 0;
  for (const Rec& r : mcapRecords(b))
    if (r.op == 0x0F) data_end = r.off;
  ASSERT_GT(data_end, 0u);
  const std::string p = write(b, ".mcap");
  expectError([&] { readAll(p); }, p, {"at byte " + std::to_string(data_end), "bad CRC: data section"});
}

TEST_F(BagErrors, McapUnknownOpcodeInDataSection) {
  std::string b = bytes("cdr_zstd_nosummary.mcap");
  const Rec c = firstChunk(b);
  b[c.off] = 0x30;
  const std::string p = write(b, ".mcap");
  expectError([&] { readAll(p); }, p, {"at byte " + std::to_string(c.off), "unknown opcode 0x30 in the data section"});
}

TEST_F(BagErrors, McapUnknownOpcodeInChunk) {
  std::string b = bytes("cdr_none.mcap");
  const Rec c = firstChunk(b);
  std::memset(&b[c.off + 9 + 24], 0, 4);  // uncompressed_crc 0: not checked
  b[c.off + 9 + 40] = 0x31;                // opcode of the chunk's first record
  const std::string p = write(b, ".mcap");
  expectError([&] { readAll(p); }, p,
              {"in the chunk at byte " + std::to_string(c.off) + ", uncompressed byte 0", "unknown opcode 0x31 inside a Chunk"});
}

TEST_F(BagErrors, McapUnsupportedCompression) {
  std::string b = bytes("cdr_zstd_nosummary.mcap");
  const Rec c = firstChunk(b);
  ASSERT_EQ(b.substr(c.off + 9 + 32, 4), "zstd");
  b[c.off + 9 + 34] = 'x';
  const std::string p = write(b, ".mcap");
  expectError([&] { readAll(p); }, p, {"at byte " + std::to_string(c.off + 9 + 44), "unsupported compression 'zsxd'"});
}

TEST_F(BagErrors, McapCorruptZstdChunk) {
  std::string b = bytes("cdr_zstd_nosummary.mcap");
  const Rec c = firstChunk(b);
  const std::uint64_t records = c.off + 9 + 44;
  std::memset(&b[records], 0x5A, 4);  // the zstd frame magic
  const std::string p = write(b, ".mcap");
  expectError([&] { readAll(p); }, p, {"at byte " + std::to_string(records), "corrupt zstd chunk"});
}

TEST_F(BagErrors, UnknownMessageEncoding) {
  const std::string p = dir_ + "/extra_topics.mcap";
  expectError([&] { readTopic(p, "/json"); }, p, {"unknown message encoding 'json'", "/json"});
}

TEST_F(BagErrors, MissingTopic) {
  const std::string p = dir_ + "/extra_topics.mcap";
  expectError([&] { readTopic(p, "/nope"); }, p, {"missing topic '/nope'", "/points (sensor_msgs/msg/PointCloud2)"});
}

TEST_F(BagErrors, EmptyTopic) {
  const std::string p = dir_ + "/extra_topics.mcap";
  expectError([&] { readTopic(p, "/empty"); }, p, {"empty topic '/empty'"});
}

TEST_F(BagErrors, UnknownMessageType) {
  const std::string p = dir_ + "/extra_topics.mcap";
  expectError([&] { readTopic(p, "/imu"); }, p, {"unknown message type 'sensor_msgs/msg/Imu'"});
}

TEST_F(BagErrors, BadPointClouds) {
  const std::string p = dir_ + "/bad_clouds.mcap";
  const std::pair<const char*, const char*> cases[] = {
      {"/short_data", "mismatched sizes: data holds"},
      {"/small_step", "point_step too small: PointField 'time' ends at byte 22 of a point, point_step is 20"},
      {"/no_z", "lacks an x, y or z field"},
      {"/int_x", "PointField 'x' is datatype 5, expected FLOAT32 (7) or FLOAT64 (8)"},
      {"/bad_datatype", "PointField 'intensity' has unknown datatype 9"},
      {"/narrow_rows", "row_step 219 is less than width 10 x point_step 22"},
      {"/bad_point_num", "mismatched sizes: CustomMsg point_num is 6 but it holds 5 points"},
  };
  for (const auto& [topic, phrase] : cases) {
    SCOPED_TRACE(topic);
    expectError([&] { readTopic(p, topic); }, p, {"in the chunk at byte", phrase});
  }
}

TEST_F(BagErrors, CdrTruncatedMessage) {
  const auto bag = bag::openBag(dir_ + "/cdr_none.mcap");
  bag->select({bag->topicIndex("/velodyne/points")});
  bag::BagMessage m;
  ASSERT_TRUE(bag->next(m));
  // CDR header 4, stamp 8, frame_id "lidar" 4 + 6, pad 2, height 4, width 4: the u32 fields count
  // at byte 32 is cut.
  const std::string cut(m.data.substr(0, 34));
  const std::string where = m.origin.describe(32);
  expectError([&] { bag::decodePointCloud2(cut, bag::MessageEncoding::kCdr, m.origin); }, bag->path(),
              {where, "truncated PointCloud2 fields count"});
}

TEST_F(BagErrors, CdrUnsupportedEncapsulation) {
  const auto bag = bag::openBag(dir_ + "/cdr_none.mcap");
  bag->select({bag->topicIndex("/hesai/points")});
  bag::BagMessage m;
  ASSERT_TRUE(bag->next(m));
  std::string d(m.data);
  d[1] = 0x03;  // PL_CDR_LE
  expectError([&] { bag::decodePointCloud2(d, bag::MessageEncoding::kCdr, m.origin); }, bag->path(),
              {m.origin.describe(0), "unsupported CDR encapsulation 0x0003"});
}

TEST_F(BagErrors, Ros1WrongMagicAndOldVersion) {
  std::string b = bytes("plain.bag");
  b[9] = '1';
  b[11] = '2';  // "#ROSBAG V1.2"
  const std::string p = write(b, ".bag");
  expectError([&] { readAll(p); }, p, {"at byte 0", "format version 1.2 is not supported"});
  b[0] = '%';
  const std::string q = write(b, ".bag2");
  expectError([&] { readAll(q); }, q, {"at byte 0", "wrong magic"});
}

TEST_F(BagErrors, Ros1TruncatedFile) {
  std::string b = bytes("plain.bag");
  b.resize(b.size() / 2);
  const std::string p = write(b, ".bag");
  expectError([&] { readAll(p); }, p, {"at byte 13", "lies outside the file", "truncated file"});
}

TEST_F(BagErrors, Ros1CorruptBz2Chunk) {
  std::string b = bytes("bz2.bag");
  const std::size_t field = b.find("compression=bz2");
  ASSERT_NE(field, std::string::npos);
  const std::size_t bz = b.find("BZh", field);  // the bzip2 stream of the first chunk
  ASSERT_NE(bz, std::string::npos);
  std::memset(&b[bz + 10], 0x00, 16);
  const std::string p = write(b, ".bag");
  expectError([&] { readAll(p); }, p, {"at byte " + std::to_string(bz), "corrupt bz2 chunk"});
}

TEST_F(BagErrors, Ros1UnsupportedCompression) {
  std::string b = bytes("lz4.bag");
  const std::size_t field = b.find("compression=lz4");
  ASSERT_NE(field, std::string::npos);
  b[field + 14] = '5';
  const std::string p = write(b, ".bag");
  expectError([&] { readAll(p); }, p, {"unsupported compression 'lz5'", "at byte"});
}

TEST_F(BagErrors, Ros1IndexPointsPastTheEnd) {
  std::string b = bytes("plain.bag");
  const std::size_t field = b.find("chunk_pos=");
  ASSERT_NE(field, std::string::npos);
  const std::uint64_t far = b.size() + 5;
  std::memcpy(&b[field + 10], &far, 8);
  const std::string p = write(b, ".bag");
  expectError([&] { readAll(p); }, p, {"chunk_pos " + std::to_string(far) + " lies past the end of the file"});
}

TEST_F(BagErrors, SqliteNotARosbag2) {
  const std::string p = write(std::string("SQLite format 3\0", 16) + std::string(4096, 'x'), ".db3");
  expectError([&] { readAll(p); }, p, {"SQLite"});
}

TEST_F(BagErrors, FolderWithoutBags) {
  const std::string d = dir_ + "/malformed_empty_folder";
  std::filesystem::create_directories(d);
  expectError([&] { readAll(d); }, d, {"a rosbag2 folder without .db3 or .mcap files"});
}

TEST_F(BagErrors, CorruptLengthIsRefusedBeforeAllocating) {
  std::string b = bytes("cdr_zstd_nosummary.mcap");
  const Rec c = firstChunk(b);
  const std::uint64_t huge = std::uint64_t{1} << 40;
  std::memcpy(&b[c.off + 9 + 16], &huge, 8);  // uncompressed_size
  const std::string p = write(b, ".mcap");
  expectError([&] { readAll(p); }, p, {"at byte " + std::to_string(c.off), "exceeds the reader's limit"});
}

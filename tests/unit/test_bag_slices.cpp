// Messages read by slices (ReadLimits::message_slice_bytes, BagMessage::body): every bag of
// tests/fixtures/write_bags.py decodes to the same scans, bit for bit, whether its messages come
// whole or by slices (a tiny slice forces every uncompressed message through the sliced decoder);
// and a scan stream over clouds far larger than its slice never holds a message whole beside the
// decoded scan, measured by counting this binary's heap (operator new) and SQLite's own.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "rigcal/io/bag/bag_reader.h"
#include "rigcal/io/bag/bag_scans.h"
#include "rigcal/io/bag/scan_decoder.h"
#include "support/bag_fixtures.h"
#include "support/counted_heap.h"


using namespace rigcal;
using rigcal::test::g_live;
using rigcal::test::g_peak;
using rigcal::test::resetPeak;

namespace {

struct Decoded {
  std::vector<Scan> scans;
  std::size_t bodies = 0;  ///< messages that came as a body (by slices)
};

/// Every lidar message of `path` decoded in log-time order, with `limits`.
Decoded decodeAll(const std::string& path, const bag::ReadLimits& limits) {
  const auto bag = bag::openBag(path, limits);
  std::vector<std::size_t> topics;
  std::vector<bag::ScanMessageType> types(bag->topics().size());
  for (std::size_t t = 0; t < bag->topics().size(); ++t) {
    types[t] = bag::scanMessageType(bag->topics()[t], path);
    topics.push_back(t);
  }
  bag->select(topics);
  Decoded d;
  bag::BagMessage m;
  while (bag->next(m)) {
    if (m.body) ++d.bodies;
    d.scans.push_back(bag::decodeScan(m, types[m.topic], bag->encodingOf(m.topic)));
  }
  return d;
}

void expectSameScans(const std::vector<Scan>& a, const std::vector<Scan>& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].stamp_ns, b[k].stamp_ns) << what << " message " << k;
    ASSERT_EQ(a[k].points.cols(), b[k].points.cols()) << what << " message " << k;
    ASSERT_EQ(a[k].intensity, b[k].intensity) << what << " message " << k;
    ASSERT_EQ(a[k].time_s, b[k].time_s) << what << " message " << k;
    for (Eigen::Index i = 0; i < a[k].points.cols(); ++i)
      for (int r = 0; r < 3; ++r)
        ASSERT_EQ(a[k].points(r, i), b[k].points(r, i)) << what << " message " << k << " point " << i;
  }
}

struct Case {
  friend std::ostream& operator<<(std::ostream& os, const Case& c) { return os << c.file; }
  const char* file;
  bool sliced;  ///< its messages lie uncompressed (MCAP / ROS 1 chunks) or in SQLite rows
};

const Case kCases[] = {
    {"cdr_zstd.mcap", false},   {"cdr_lz4.mcap", false},        {"cdr_none.mcap", true},
    {"cdr_zstd_nosummary.mcap", false}, {"cdr_small_chunks.mcap", false}, {"cdr_unchunked.mcap", false},
    {"cdr_bigendian.mcap", false}, {"cdr_shuffled.mcap", false}, {"ros1_lz4.mcap", false},
    {"rosbag2_sqlite", true},  {"rosbag2_mcap", true},        {"plain.bag", true},
    {"bz2.bag", false},         {"lz4.bag", false},             {"large_none.mcap", true},
    {"large_zstd.mcap", false}, {"large_plain.bag", true},      {"large_sqlite", true},
};

class BagSlices : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    dir_ = rigcal::test::bagFixtureDir();
    ASSERT_FALSE(dir_.empty());
    ASSERT_TRUE(std::filesystem::exists(path()))
        << path() << " is missing: the fixture directory is older than write_bags.py (run the bag_fixtures test)";
  }
  std::string path() const { return dir_ + "/" + GetParam().file; }
  std::string dir_;
};

}  // namespace

TEST_P(BagSlices, SlicedMessagesDecodeToTheWholeMessagesScans) {
  const Decoded whole = decodeAll(path(), {});
  EXPECT_EQ(whole.bodies, 0u);
  for (const std::uint64_t slice : {std::uint64_t{37}, std::uint64_t{1000}, bag::kScanSliceBytes}) {
    bag::ReadLimits limits;
    limits.message_slice_bytes = slice;
    const Decoded sliced = decodeAll(path(), limits);
    expectSameScans(sliced.scans, whole.scans, path() + " slice " + std::to_string(slice));
    if (!GetParam().sliced) {
      EXPECT_EQ(sliced.bodies, 0u) << "slice " << slice;
    } else if (slice < 1000) {
      EXPECT_EQ(sliced.bodies, sliced.scans.size()) << "slice " << slice;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllFixtures, BagSlices, ::testing::ValuesIn(kCases));

namespace {

class LargeClouds : public ::testing::TestWithParam<const char*> {};

}  // namespace

// The scan stream's peak heap during each next() (reading, decoding) above what was live before it,
// against the decoded scan it returns plus half the message: holding the message whole beside the
// scan (as a chunk or row buffer) exceeds that; decoding it by slices of kScanSliceBytes does not.
// Eigen's point storage is not operator new, so the scan counts its intensity and time columns.
TEST_P(LargeClouds, TheStreamNeverHoldsAMessageWholeBesideItsScan) {
  const std::string dir = rigcal::test::bagFixtureDir();
  ASSERT_FALSE(dir.empty());
  const std::string path = dir + "/" + GetParam();
  ASSERT_TRUE(std::filesystem::exists(path)) << path << " is missing (run the bag_fixtures test)";
  // The message sizes, in stream order, from a reader that returns them whole.
  std::vector<std::uint64_t> message_bytes;
  {
    const auto bag = bag::openBag(path);
    std::vector<std::size_t> all(bag->topics().size());
    for (std::size_t t = 0; t < all.size(); ++t) all[t] = t;
    bag->select(all);
    bag::BagMessage m;
    while (bag->next(m)) message_bytes.push_back(m.data.size());
  }
  ASSERT_EQ(message_bytes.size(), 6u);
  std::vector<bag::LidarTopic> lidars;
  for (const char* t : {"/velodyne/points", "/ouster/points", "/bigendian/points"}) lidars.push_back({t, {}});
  bag::BagScanStream stream({path}, lidars);
  if (std::string(GetParam()).find("sqlite") != std::string::npos) {
    ASSERT_GT(sqlite3_memory_used(), 0) << "SQLite's memory statistics are off: its share would go uncounted";
  }
  std::size_t k = 0, lidar = 0;
  for (;; ++k) {
    Scan scan;
    const std::int64_t before = g_live.load(), sqlite_before = sqlite3_memory_used();
    resetPeak();
    sqlite3_memory_highwater(1);
    const bool more = stream.next(lidar, scan);
    const std::int64_t peak = g_peak.load() - before + (sqlite3_memory_highwater(0) - sqlite_before);
    if (!more) break;
    ASSERT_LT(k, message_bytes.size());
    const auto scan_bytes = static_cast<std::int64_t>(4 * (scan.intensity.capacity() + scan.time_s.capacity()));
    const auto half_message = static_cast<std::int64_t>(message_bytes[k] / 2);
    // The bound must be able to fail: half a message is more than the slices the decoder reads.
    ASSERT_GT(half_message, static_cast<std::int64_t>(bag::kScanSliceBytes + 64 * 1024 + 16 * 1024));
    std::printf("%s message %zu: %llu B, peak %lld B = scan %lld B + %.2f messages\n", GetParam(), k,
                static_cast<unsigned long long>(message_bytes[k]), static_cast<long long>(peak),
                static_cast<long long>(scan_bytes), double(peak - scan_bytes) / double(message_bytes[k]));
    EXPECT_LE(peak, scan_bytes + half_message) << GetParam() << " message " << k;
  }
  EXPECT_EQ(k, message_bytes.size());
}

INSTANTIATE_TEST_SUITE_P(Uncompressed, LargeClouds,
                         ::testing::Values("large_none.mcap", "large_plain.bag", "large_sqlite"));

// Every container, compression and message layout of tests/fixtures/write_bags.py (written by the
// `mcap` and `rosbags` Python packages) decodes to exactly the values the writer recorded: topic
// list, types and counts; scans in log-time order; stamps, points, intensities and per-point times
// bit for bit (and the per-point times within 2 us of the simulated ones they encode).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <fstream>
#include <filesystem>
#include <map>

#include "rigcal/core/error.h"
#include "rigcal/io/bag/bag_reader.h"
#include "rigcal/io/bag/bag_scans.h"
#include "rigcal/io/bag/scan_decoder.h"
#include "support/bag_fixtures.h"

using namespace rigcal;
using rigcal::test::ExpectedBag;

namespace {

struct Case {
  friend std::ostream& operator<<(std::ostream& os, const Case& c) { return os << c.file; }
  const char* file;
  const char* format;
  const char* encoding;
  bool indexed;  ///< the reader opens it from its index (else: one linear scan)
};

const Case kCases[] = {
    {"cdr_zstd.mcap", "mcap", "cdr", true},
    {"cdr_lz4.mcap", "mcap", "cdr", true},
    {"cdr_none.mcap", "mcap", "cdr", true},
    {"cdr_zstd_nosummary.mcap", "mcap", "cdr", false},
    {"cdr_lz4_nosummary.mcap", "mcap", "cdr", false},
    {"cdr_small_chunks.mcap", "mcap", "cdr", true},
    {"cdr_unchunked.mcap", "mcap", "cdr", false},
    {"cdr_bigendian.mcap", "mcap", "cdr", true},
    {"cdr_shuffled.mcap", "mcap", "cdr", true},
    {"ros1_lz4.mcap", "mcap", "ros1", true},
    {"rosbag2_sqlite", "rosbag2-sqlite", "cdr", true},
    {"rosbag2_sqlite/rosbag2_sqlite.db3", "rosbag2-sqlite", "cdr", true},
    {"rosbag2_mcap", "mcap", "cdr", true},
    {"plain.bag", "ros1", "ros1", true},
    {"bz2.bag", "ros1", "ros1", true},
    {"lz4.bag", "ros1", "ros1", true},
};

std::string ros2Type(std::string t) {
  if (t.find("/msg/") == std::string::npos) t.insert(t.find('/'), "/msg");
  return t;
}

class BagFormats : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    dir_ = rigcal::test::bagFixtureDir();
    ASSERT_FALSE(dir_.empty());
    expected_ = rigcal::test::readExpected(dir_);
    ASSERT_EQ(expected_.topics.size(), 7u);
    ASSERT_EQ(expected_.messages.size(), 21u);
  }
  std::string path() const { return dir_ + "/" + GetParam().file; }
  std::string dir_;
  ExpectedBag expected_;
};

}  // namespace

TEST_P(BagFormats, TopicsTypesAndCounts) {
  const auto bag = bag::openBag(path());
  EXPECT_EQ(bag->formatName(), GetParam().format);
  EXPECT_EQ(bag->indexed(), GetParam().indexed);
  ASSERT_EQ(bag->topics().size(), expected_.topics.size());
  for (const auto& t : bag->topics()) {
    ASSERT_TRUE(expected_.topics.count(t.name)) << t.name;
    EXPECT_EQ(ros2Type(t.type), expected_.topics[t.name].first) << t.name;
    EXPECT_EQ(t.message_count, expected_.topics[t.name].second) << t.name;
    EXPECT_EQ(t.encoding, GetParam().encoding) << t.name;
  }
}

namespace {

/// Every scan of every topic of `path` equals what write_bags.py recorded, in log-time order.
void expectScansAsWritten(const std::string& path, const ExpectedBag& expected_) {

  std::vector<bag::LidarTopic> lidars;
  for (const auto& [name, info] : expected_.topics) lidars.push_back({name, {}});
  bag::BagScanStream stream({path}, lidars);
  // Expected messages per topic in write order; log-time order across topics.
  std::map<std::string, std::vector<const rigcal::test::ExpectedMessage*>> want;
  for (const auto& m : expected_.messages) want[m.topic].push_back(&m);
  for (auto& [t, v] : want)
    std::stable_sort(v.begin(), v.end(), [](auto* a, auto* b) { return a->log_time_ns < b->log_time_ns; });
  std::map<std::string, std::size_t> seen;
  std::int64_t last_stamp = 0;
  std::size_t lidar = 0, total = 0;
  Scan scan;
  while (stream.next(lidar, scan)) {
    const std::string& topic = lidars.at(lidar).topic;
    const std::size_t k = seen[topic]++;
    ASSERT_LT(k, want[topic].size()) << topic;
    const auto& m = *want[topic][k];
    EXPECT_EQ(scan.stamp_ns, m.stamp_ns) << topic;
    // The writer's log time is stamp + 5 ms for every message, so stamps follow log-time order.
    EXPECT_GE(scan.stamp_ns, last_stamp) << topic << " message " << k << " out of log-time order";
    last_stamp = scan.stamp_ns;
    ASSERT_EQ(scan.size(), m.points.size()) << topic << " message " << k;
    ASSERT_EQ(scan.intensity.size(), scan.size());
    ASSERT_EQ(scan.time_s.size(), scan.size());
    for (std::size_t i = 0; i < scan.size(); ++i) {
      const auto& p = m.points[i];
      const auto c = static_cast<Eigen::Index>(i);
      ASSERT_EQ(scan.points(0, c), static_cast<float>(p.x)) << topic << " point " << i;
      ASSERT_EQ(scan.points(1, c), static_cast<float>(p.y)) << topic << " point " << i;
      ASSERT_EQ(scan.points(2, c), static_cast<float>(p.z)) << topic << " point " << i;
      ASSERT_EQ(scan.intensity[i], static_cast<float>(p.intensity)) << topic << " point " << i;
      ASSERT_EQ(scan.time_s[i], static_cast<float>(p.time_s)) << topic << " point " << i;
      ASSERT_NEAR(scan.time_s[i], p.true_time_s, 2e-6) << topic << " point " << i;
    }
    ++total;
  }
  EXPECT_EQ(total, expected_.messages.size());
}

}  // namespace

TEST_P(BagFormats, ScansDecodeExactlyInLogTimeOrder) { expectScansAsWritten(path(), expected_); }

TEST_P(BagFormats, SelectingOneTopicReturnsOnlyItsMessages) {
  const auto bag = bag::openBag(path());
  const std::size_t t = bag->topicIndex("/ouster/points");
  bag->select({t});
  bag::BagMessage m;
  std::size_t n = 0;
  std::int64_t last = 0;
  while (bag->next(m)) {
    EXPECT_EQ(m.topic, t);
    EXPECT_GE(m.log_time_ns, last);
    last = m.log_time_ns;
    ++n;
  }
  EXPECT_EQ(n, 3u);
  // select() rewinds.
  bag->select({t});
  EXPECT_TRUE(bag->next(m));
  // No topic: no message.
  bag->select({});
  EXPECT_FALSE(bag->next(m));
}

// BagScanStream::select: a second pass over a subset of the lidars rewinds and returns exactly
// their scans of the first pass over all, in the same order (the stop-detection passes rely on it).
TEST_P(BagFormats, ScanStreamSelectRewindsToTheChosenLidars) {
  std::vector<bag::LidarTopic> lidars;
  for (const auto& [name, info] : expected_.topics) lidars.push_back({name, {}});
  ASSERT_GE(lidars.size(), 3u);
  bag::BagScanStream stream({path()}, lidars);
  std::vector<std::pair<std::size_t, Scan>> all;
  std::size_t k = 0;
  Scan scan;
  while (stream.next(k, scan)) all.push_back({k, std::move(scan)});
  EXPECT_EQ(all.size(), expected_.messages.size());
  for (const std::vector<std::size_t>& subset : std::vector<std::vector<std::size_t>>{{2, 0}, {1}, {}}) {
    stream.select(subset);
    std::vector<std::pair<std::size_t, Scan>> want;
    for (const auto& [lidar, s] : all)
      if (std::find(subset.begin(), subset.end(), lidar) != subset.end()) want.push_back({lidar, s});
    std::size_t n = 0;
    while (stream.next(k, scan)) {
      ASSERT_LT(n, want.size());
      EXPECT_EQ(k, want[n].first);
      EXPECT_EQ(scan.stamp_ns, want[n].second.stamp_ns);
      EXPECT_TRUE(scan.points == want[n].second.points);
      EXPECT_EQ(scan.time_s, want[n].second.time_s);
      ++n;
    }
    EXPECT_EQ(n, want.size());
  }
}

// A ROS 1 bag whose recorder died before writing the index (index_pos 0, no index section) is
// scanned once and reads the same.
TEST_F(BagFormats, Ros1BagWithoutIndexIsScanned) {
  std::string b = rigcal::test::fileBytes(dir_ + "/plain.bag");
  const std::size_t field = b.find("index_pos=");
  ASSERT_NE(field, std::string::npos);
  std::uint64_t index_pos = 0;
  std::memcpy(&index_pos, &b[field + 10], 8);
  ASSERT_GT(index_pos, 0u);
  ASSERT_LT(index_pos, b.size());
  b.resize(index_pos);
  std::memset(&b[field + 10], 0, 8);
  const std::string p = dir_ + "/unindexed.bag";
  std::ofstream(p, std::ios::binary) << b;
  const auto bag = bag::openBag(p);
  EXPECT_FALSE(bag->indexed());
  for (const auto& t : bag->topics()) EXPECT_EQ(t.message_count, 3u) << t.name;
  expectScansAsWritten(p, expected_);
}

// Streaming: one chunk in memory at a time, for a bag written in log-time order (219 chunks of
// 2 KiB) and for one whose chunks are out of time order in the file (read by seeking).
TEST_F(BagFormats, ChunksAreReadOneAtATime) {
  for (const char* name : {"cdr_small_chunks.mcap", "cdr_shuffled.mcap", "plain.bag"}) {
    const auto bag = bag::openBag(dir_ + "/" + name);
    std::vector<std::size_t> all(bag->topics().size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
    bag->select(all);
    bag::BagMessage m;
    std::size_t n = 0;
    while (bag->next(m)) ++n;
    EXPECT_EQ(n, 21u) << name;
    EXPECT_EQ(bag->peakChunksInMemory(), 1u) << name;
  }
}

INSTANTIATE_TEST_SUITE_P(AllFixtures, BagFormats, ::testing::ValuesIn(kCases), [](const auto& info) {
  std::string s = info.param.file;
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return s;
});

TEST(BagMerge, TwoBagsOfOneRecordingMergeInLogTimeOrder) {
  const std::string dir = rigcal::test::bagFixtureDir();
  ASSERT_FALSE(dir.empty());
  const auto bag = bag::openBags({dir + "/cdr_zstd.mcap", dir + "/rosbag2_sqlite"});
  EXPECT_EQ(bag->formatName(), "merged");
  ASSERT_EQ(bag->topics().size(), 7u);
  for (const auto& t : bag->topics()) EXPECT_EQ(t.message_count, 6u) << t.name;
  std::vector<std::size_t> all(bag->topics().size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  bag->select(all);
  bag::BagMessage m;
  std::int64_t last = 0;
  std::size_t n = 0;
  while (bag->next(m)) {
    EXPECT_GE(m.log_time_ns, last);
    last = m.log_time_ns;
    ++n;
  }
  EXPECT_EQ(n, 42u);
}

TEST(BagMerge, RosOneAndRosTwoTypesOfOneTopicDisagree) {
  const std::string dir = rigcal::test::bagFixtureDir();
  ASSERT_FALSE(dir.empty());
  try {
    bag::openBags({dir + "/cdr_zstd.mcap", dir + "/plain.bag"});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kData);
    EXPECT_NE(std::string(e.what()).find("plain.bag"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("in an earlier bag"), std::string::npos) << e.what();
  }
}

// The fuzz seeds (tests/fuzz/corpus/{mcap,pointcloud2_cdr}, written by write_bags.py --seeds) are
// valid inputs, so fuzzing starts deep inside the readers.
TEST(BagFuzzSeeds, SeedsAreValidBagsAndClouds) {
  namespace fs = std::filesystem;
  const fs::path corpus = fs::path(RIGCAL_SOURCE_DIR) / "tests" / "fuzz" / "corpus";
  std::size_t bags = 0, clouds = 0;
  for (const auto& e : fs::directory_iterator(corpus / "mcap")) {
    const auto bag = bag::openBagBytes(rigcal::test::fileBytes(e.path().string()), e.path().string());
    std::vector<std::size_t> all(bag->topics().size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
    bag->select(all);
    bag::BagMessage m;
    std::size_t n = 0;
    while (bag->next(m)) {
      EXPECT_EQ(bag::decodePointCloud2(m.data, bag::MessageEncoding::kCdr, m.origin).size() > 0, true) << e.path();
      ++n;
    }
    EXPECT_GE(n, 1u) << e.path();
    ++bags;
  }
  for (const auto& e : fs::directory_iterator(corpus / "pointcloud2_cdr")) {
    const std::string b = rigcal::test::fileBytes(e.path().string());
    const Scan s = bag::decodePointCloud2(std::string_view(b).substr(1), bag::MessageEncoding::kCdr,
                                          bag::ByteOrigin{e.path().string(), 1, -1, -1});
    EXPECT_GE(s.size(), 7u) << e.path();
    ++clouds;
  }
  EXPECT_EQ(bags, 5u);
  EXPECT_EQ(clouds, 12u);
}

// Inputs that once hung or crashed a bag fuzz target (tests/fuzz/corpus/bag_regressions; the first
// byte is the fuzz target's option byte) now decode or give a rigcal::Error, promptly.
TEST(BagFuzzSeeds, RegressionInputsDecodeOrFail) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(RIGCAL_SOURCE_DIR) / "tests" / "fuzz" / "corpus" / "bag_regressions";
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string b = rigcal::test::fileBytes(e.path().string());
    const auto t0 = std::chrono::steady_clock::now();
    try {
      const Scan s = bag::decodePointCloud2(std::string_view(b).substr(1), bag::MessageEncoding::kCdr,
                                            bag::ByteOrigin{e.path().string(), 1, -1, -1});
      EXPECT_EQ(s.size(), 0u) << e.path();  // width 0: an empty cloud
    } catch (const Error&) {
    }
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0) << e.path();
    ++n;
  }
  EXPECT_GE(n, 1u);
}

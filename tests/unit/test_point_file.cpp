// Point file readers on files generated here (hand-written bytes, independent of the writers) and
// on malformed files: every malformed file gives a rigcal::Error naming the file, never a crash.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "rigcal/core/error.h"
#include "rigcal/io/point_file.h"

using namespace rigcal;
namespace fs = std::filesystem;

namespace {

fs::path tempDir() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() /
                 ("rigcal_test_point_file_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                  "_" + std::to_string(std::random_device{}()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

std::string writeFile(const std::string& name, const std::string& bytes) {
  const fs::path p = tempDir() / name;
  std::ofstream out(p, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return p.string();
}

std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

template <typename T>
void put(std::string& s, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  s.append(b, sizeof(T));
}

template <typename T>
void putBigEndian(std::string& s, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  std::reverse(b, b + sizeof(T));
  s.append(b, sizeof(T));
}

// LZF stream of literal runs only (control byte c < 32: c + 1 literal bytes follow) - a valid LZF
// stream any decoder must accept, written without any compressor.
std::string lzfLiterals(const std::string& raw) {
  std::string out;
  for (std::size_t i = 0; i < raw.size(); i += 32) {
    const std::size_t n = std::min<std::size_t>(32, raw.size() - i);
    out.push_back(static_cast<char>(n - 1));
    out.append(raw, i, n);
  }
  return out;
}

struct Pt {
  float x, y, z, intensity;
  double t;
  std::int32_t label;
};

// Five points: two good, one NaN, one at the origin, one at 300 m.
std::vector<Pt> samplePoints() {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  return {{1.5f, -2.25f, 0.5f, 10.0f, 0.01, 3},
          {nan, 1.0f, 1.0f, 11.0f, 0.02, 4},
          {0.0f, 0.0f, 0.0f, 12.0f, 0.03, 5},
          {300.0f, 0.0f, 0.0f, 13.0f, 0.04, 6},
          {-4.0f, 8.0f, 2.0f, 14.0f, 0.05, 7}};
}

std::string pcdHeader(const std::string& fields, const std::string& size, const std::string& type,
                      const std::string& count, std::size_t n, const std::string& data) {
  std::ostringstream h;
  h << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " << fields << "\nSIZE " << size
    << "\nTYPE " << type << "\nCOUNT " << count << "\nWIDTH " << n << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS "
    << n << "\nDATA " << data << "\n";
  return h.str();
}

// Binary point record: x y z F4, intensity U2, pad _ (U1 x3), t F8, plane_id I4.
std::string binaryRecord(const Pt& p) {
  std::string s;
  put(s, p.x);
  put(s, p.y);
  put(s, p.z);
  put(s, static_cast<std::uint16_t>(p.intensity));
  s.append(3, '\0');
  put(s, p.t);
  put(s, p.label);
  return s;
}
const char* kBinFields = "x y z intensity _ t plane_id";
const char* kBinSizes = "4 4 4 2 1 8 4";
const char* kBinTypes = "F F F U U F I";
const char* kBinCounts = "1 1 1 1 3 1 1";

void expectSampleScan(const PointFileResult& r, bool with_labels = true) {
  const auto pts = samplePoints();
  EXPECT_EQ(r.stats.points_read, 5u);
  EXPECT_EQ(r.stats.dropped_nonfinite, 1u);
  EXPECT_EQ(r.stats.dropped_zero, 1u);
  EXPECT_EQ(r.stats.dropped_range, 1u);  // 300 m > max_range_m 100
  ASSERT_EQ(r.scan.size(), 2u);
  EXPECT_EQ(r.stats.points_kept, 2u);
  const int kept[2] = {0, 4};
  for (int k = 0; k < 2; ++k) {
    const Pt& p = pts[kept[k]];
    EXPECT_FLOAT_EQ(r.scan.points(0, k), p.x);
    EXPECT_FLOAT_EQ(r.scan.points(1, k), p.y);
    EXPECT_FLOAT_EQ(r.scan.points(2, k), p.z);
    ASSERT_EQ(r.scan.intensity.size(), 2u);
    EXPECT_FLOAT_EQ(r.scan.intensity[k], p.intensity);
    ASSERT_EQ(r.scan.time_s.size(), 2u);
    EXPECT_NEAR(r.scan.time_s[k], p.t, 1e-7);
    if (with_labels) {
      ASSERT_EQ(r.scan.label.size(), 2u);
      EXPECT_EQ(r.scan.label[k], p.label);
    }
  }
}

ReadOptions sampleOptions() {
  ReadOptions o;
  o.max_range_m = 100.0;
  o.stamp_ns = 1234;
  return o;
}

template <typename F>
std::string expectDataError(F&& f, const std::string& path) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kData) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a rigcal::Error: " << e.what();
    return {};
  }
  ADD_FAILURE() << "no error for " << path;
  return {};
}

}  // namespace

TEST(PointFile, AsciiPcd) {
  std::string s = pcdHeader("x y z intensity t plane_id", "4 4 4 4 8 4", "F F F F F I", "1 1 1 1 1 1", 5, "ascii");
  for (const Pt& p : samplePoints()) {
    std::ostringstream line;
    line.precision(10);
    line << (std::isnan(p.x) ? std::string("nan") : std::to_string(p.x)) << ' ' << p.y << ' ' << p.z << ' '
         << p.intensity << ' ' << p.t << ' ' << p.label << "\r\n";  // CRLF on purpose
    s += line.str();
  }
  const std::string path = writeFile("ascii.pcd", s);
  const PointFileResult r = readPointFile(path, sampleOptions());
  EXPECT_EQ(r.stats.format, "pcd-ascii");
  EXPECT_EQ(r.stats.time_field, "t");
  EXPECT_EQ(r.scan.stamp_ns, 1234);
  expectSampleScan(r);
}

TEST(PointFile, BinaryPcdWithPaddingAndMixedTypes) {
  std::string s = pcdHeader(kBinFields, kBinSizes, kBinTypes, kBinCounts, 5, "binary");
  for (const Pt& p : samplePoints()) s += binaryRecord(p);
  const std::string path = writeFile("binary.pcd", s);
  const PointFileResult r = readPointFile(path, sampleOptions());
  EXPECT_EQ(r.stats.format, "pcd-binary");
  expectSampleScan(r);
}

TEST(PointFile, BinaryCompressedPcdHandWritten) {
  // Column-major (one block per field) payload, as binary_compressed stores it.
  const auto pts = samplePoints();
  std::string soa;
  for (const Pt& p : pts) put(soa, p.x);
  for (const Pt& p : pts) put(soa, p.y);
  for (const Pt& p : pts) put(soa, p.z);
  for (const Pt& p : pts) put(soa, static_cast<std::uint16_t>(p.intensity));
  for (const Pt& p : pts) put(soa, p.t);
  for (const Pt& p : pts) put(soa, p.label);
  const std::string lzf = lzfLiterals(soa);
  std::string s = pcdHeader("x y z intensity t plane_id", "4 4 4 2 8 4", "F F F U F I", "1 1 1 1 1 1", 5,
                            "binary_compressed");
  put(s, static_cast<std::uint32_t>(lzf.size()));
  put(s, static_cast<std::uint32_t>(soa.size()));
  s += lzf;
  const std::string path = writeFile("compressed.pcd", s);
  const PointFileResult r = readPointFile(path, sampleOptions());
  EXPECT_EQ(r.stats.format, "pcd-binary_compressed");
  expectSampleScan(r);
}

TEST(PointFile, PlyAsciiWithOtherElements) {
  std::ostringstream s;
  s << "ply\nformat ascii 1.0\ncomment test\nelement camera 2\nproperty float a\nproperty list uchar int idx\n"
       "element vertex 5\nproperty float x\nproperty float y\nproperty float z\nproperty float scalar_intensity\n"
       "property double time\nproperty int plane_id\nelement face 1\nproperty list uchar int vertex_indices\n"
       "end_header\n";
  s << "1.0 3 1 2 3\n2.0 0\n";
  for (const Pt& p : samplePoints())
    s << (std::isnan(p.x) ? std::string("nan") : std::to_string(p.x)) << ' ' << p.y << ' ' << p.z << ' '
      << p.intensity << ' ' << p.t << ' ' << p.label << '\n';
  s << "3 0 1 2\n";
  const std::string path = writeFile("ascii.ply", s.str());
  const PointFileResult r = readPointFile(path, sampleOptions());
  EXPECT_EQ(r.stats.format, "ply-ascii");
  EXPECT_EQ(r.stats.time_field, "time");
  expectSampleScan(r);
}

TEST(PointFile, PlyBinaryBothEndiannesses) {
  for (bool big : {false, true}) {
    std::string s = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                    " 1.0\nelement grid 2\nproperty list uchar int idx\nelement vertex 5\nproperty float x\n"
                    "property float y\nproperty float z\nproperty ushort intensity\nproperty double t\n"
                    "property int plane_id\nend_header\n";
    auto p16 = [&](std::uint16_t v) { big ? putBigEndian(s, v) : put(s, v); };
    auto p32 = [&](auto v) { big ? putBigEndian(s, v) : put(s, v); };
    // grid: item 0 with 2 indices, item 1 with none.
    s.push_back(2);
    p32(std::int32_t(7));
    p32(std::int32_t(8));
    s.push_back(0);
    for (const Pt& p : samplePoints()) {
      p32(p.x);
      p32(p.y);
      p32(p.z);
      p16(static_cast<std::uint16_t>(p.intensity));
      p32(p.t);
      p32(p.label);
    }
    const std::string path = writeFile(big ? "big.ply" : "little.ply", s);
    const PointFileResult r = readPointFile(path, sampleOptions());
    EXPECT_EQ(r.stats.format, big ? "ply-binary_big_endian" : "ply-binary_little_endian");
    expectSampleScan(r);
  }
}

TEST(PointFile, KittiBin) {
  std::string s;
  for (const Pt& p : samplePoints()) {
    put(s, p.x);
    put(s, p.y);
    put(s, p.z);
    put(s, p.intensity);
  }
  const std::string path = writeFile("000001.bin", s);
  const PointFileResult r = readPointFile(path, sampleOptions());
  EXPECT_EQ(r.stats.format, "kitti-bin");
  EXPECT_EQ(r.stats.points_read, 5u);
  ASSERT_EQ(r.scan.size(), 2u);
  EXPECT_FLOAT_EQ(r.scan.points(1, 1), 8.0f);
  EXPECT_FLOAT_EQ(r.scan.intensity[1], 14.0f);
  EXPECT_FALSE(r.scan.hasTime());
}

TEST(PointFile, WritersRoundTrip) {
  Scan scan;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-30.f, 30.f);
  const int n = 1000;
  scan.points.resize(3, n);
  for (int i = 0; i < n; ++i) {
    scan.points.col(i) << u(rng), u(rng), u(rng);
    scan.intensity.push_back(float(i % 256));
    scan.time_s.push_back(1e-4f * float(i));
    scan.label.push_back(i % 17 - 1);
  }
  auto check = [&](const std::string& path, bool time_and_labels) {
    SCOPED_TRACE(path);
    const PointFileResult r = readPointFile(path);
    ASSERT_EQ(r.scan.size(), std::size_t(n));
    EXPECT_EQ((r.scan.points - scan.points).cwiseAbs().maxCoeff(), 0.0f);
    EXPECT_EQ(r.scan.intensity, scan.intensity);
    if (time_and_labels) {
      EXPECT_EQ(r.scan.time_s, scan.time_s);
      EXPECT_EQ(r.scan.label, scan.label);
    }
  };
  for (auto [enc, name] : {std::pair{PcdEncoding::kAscii, "w_ascii.pcd"}, {PcdEncoding::kBinary, "w_bin.pcd"},
                           {PcdEncoding::kBinaryCompressed, "w_comp.pcd"}}) {
    const std::string path = (tempDir() / name).string();
    writePcd(path, scan, enc);
    check(path, true);
  }
  writePly((tempDir() / "w_bin.ply").string(), scan, true);
  check((tempDir() / "w_bin.ply").string(), true);
  writePly((tempDir() / "w_ascii.ply").string(), scan, false);
  check((tempDir() / "w_ascii.ply").string(), true);
  writeKittiBin((tempDir() / "w.bin").string(), scan);
  check((tempDir() / "w.bin").string(), false);
}

TEST(PointFile, TimeUnitAndAbsoluteTime) {
  // offset_time in nanoseconds (Livox) with the unit from the options.
  std::string s = pcdHeader("x y z offset_time", "4 4 4 4", "F F F U", "1 1 1 1", 2, "ascii");
  s += "1 2 3 0\n4 5 6 50000000\n";
  const std::string path = writeFile("livox.pcd", s);
  ReadOptions o;
  o.time_unit_s = 1e-9;
  const PointFileResult r = readPointFile(path, o);
  EXPECT_EQ(r.stats.time_field, "offset_time");
  ASSERT_EQ(r.scan.time_s.size(), 2u);
  EXPECT_NEAR(r.scan.time_s[1], 0.05, 1e-9);

  // Absolute unix seconds: relative to the stamp given, or to the first point when none is given.
  std::string a = pcdHeader("x y z timestamp", "4 4 4 8", "F F F F", "1 1 1 1", 2, "ascii");
  a += "1 2 3 1700000000.125\n4 5 6 1700000000.175\n";
  const std::string apath = writeFile("abs.pcd", a);
  ReadOptions ao;
  ao.stamp_ns = 1700000000100000000;
  PointFileResult ar = readPointFile(apath, ao);
  EXPECT_NEAR(ar.scan.time_s[0], 0.025, 1e-6);
  EXPECT_NEAR(ar.scan.time_s[1], 0.075, 1e-6);
  ao.stamp_ns = 0;
  ar = readPointFile(apath, ao);
  EXPECT_NEAR(double(ar.scan.stamp_ns) * 1e-9, 1700000000.125, 1e-6);
  EXPECT_NEAR(ar.scan.time_s[1], 0.05, 1e-6);
  EXPECT_TRUE(ar.stats.warnings.empty());

  // "none" ignores time; a named field must exist.
  ao.time_field = "none";
  EXPECT_FALSE(readPointFile(apath, ao).scan.hasTime());
  ao.time_field = "stamp";
  const std::string msg = expectDataError([&] { readPointFile(apath, ao); }, apath);
  EXPECT_NE(msg.find("'stamp'"), std::string::npos) << msg;

  // A time unit that is wrong by 1e9 gives a warning, not silence.
  ReadOptions wrong;  // seconds, but the field is in ns
  const PointFileResult w = readPointFile(path, wrong);
  EXPECT_FALSE(w.stats.warnings.empty());
}

TEST(PointFile, RangeFilterAndMinPoints) {
  std::string s = pcdHeader("x y z", "4 4 4", "F F F", "1 1 1", 4, "ascii");
  s += "0.2 0 0\n1 0 0\n10 0 0\n100 0 0\n";
  const std::string path = writeFile("ranges.pcd", s);
  ReadOptions o;
  o.min_range_m = 0.5;
  o.max_range_m = 50.0;
  const PointFileResult r = readPointFile(path, o);
  EXPECT_EQ(r.stats.dropped_range, 2u);
  ASSERT_EQ(r.scan.size(), 2u);
  EXPECT_FLOAT_EQ(r.scan.points(0, 1), 10.0f);
  o.min_valid_points = 3;
  const std::string msg = expectDataError([&] { readPointFile(path, o); }, path);
  EXPECT_NE(msg.find("only 2 valid points of 4"), std::string::npos) << msg;
}

// ---------------------------------------------------------------------------------------------
// Malformed inputs: one row per case; each must throw rigcal::Error(kData) naming the file and
// containing the expected phrase.

struct BadCase {
  std::string name;   // file name (extension selects the reader)
  std::string bytes;
  std::string phrase; // must appear in the message
};

std::vector<BadCase> badCases() {
  std::vector<BadCase> c;
  std::string good_bin = pcdHeader(kBinFields, kBinSizes, kBinTypes, kBinCounts, 5, "binary");
  for (const Pt& p : samplePoints()) good_bin += binaryRecord(p);
  c.push_back({"truncated_binary.pcd", good_bin.substr(0, good_bin.size() - 7), "truncated"});
  c.push_back({"count_mismatch.pcd",
               pcdHeader("x y z", "4 4 4", "F F F", "1 1 1", 5, "binary").replace(
                   pcdHeader("x y z", "4 4 4", "F F F", "1 1 1", 5, "binary").find("POINTS 5"), 8, "POINTS 6") +
                   std::string(60, '\0'),
               "does not match WIDTH"});
  c.push_back({"huge_count.pcd", pcdHeader("x y z", "4 4 4", "F F F", "1 1 1", 4000000000000ull, "binary") + "abc",
               "exceeds the limit"});
  c.push_back({"huge_but_allowed.pcd", pcdHeader("x y z", "4 4 4", "F F F", "1 1 1", 90000000, "binary") + "abc",
               "truncated"});
  c.push_back({"size3.pcd", pcdHeader("x y z", "4 3 4", "F F F", "1 1 1", 1, "binary") + std::string(11, '\0'),
               "SIZE expects 1, 2, 4 or 8"});
  c.push_back({"f2.pcd", pcdHeader("x y z", "4 4 2", "F F F", "1 1 1", 1, "binary") + std::string(10, '\0'),
               "TYPE F expects SIZE 4 or 8"});
  c.push_back({"sizecount.pcd", pcdHeader("x y z", "4 4", "F F F", "1 1 1", 1, "binary") + std::string(12, '\0'),
               "3 FIELDS but 2 SIZE"});
  c.push_back({"noxyz.pcd", pcdHeader("x y intensity", "4 4 4", "F F F", "1 1 1", 1, "ascii") + "1 2 3\n",
               "expected fields x y z"});
  c.push_back({"ascii_short.pcd", pcdHeader("x y z", "4 4 4", "F F F", "1 1 1", 3, "ascii") + "1 2 3\n4 5 6\n",
               "truncated"});
  c.push_back({"ascii_long.pcd",
               pcdHeader("x y z", "4 4 4", "F F F", "1 1 1", 1, "ascii") + "1 2 3\n4 5 6\n", "has more"});
  c.push_back({"ascii_fields.pcd", pcdHeader("x y z", "4 4 4", "F F F", "1 1 1", 2, "ascii") + "1 2 3\n4.000 5.000\n",
               "expected 3 values, found 2"});
  c.push_back({"ascii_text.pcd", pcdHeader("x y z", "4 4 4", "F F F", "1 1 1", 1, "ascii") + "1 two 3\n",
               "not a number"});
  c.push_back({"no_data.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\n", "no DATA line"});
  c.push_back({"bad_data.pcd", pcdHeader("x y z", "4 4 4", "F F F", "1 1 1", 1, "lzma"), "DATA expects"});
  c.push_back({"garbage.pcd", std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16), "unknown PCD header keyword"});
  c.push_back({"empty.pcd", "", "empty file (0 bytes)"});
  {
    std::string h = pcdHeader("x y z", "4 4 4", "F F F", "1 1 1", 10, "binary_compressed");
    std::string cmp = h;
    put(cmp, std::uint32_t(1000));
    put(cmp, std::uint32_t(120));
    cmp += "short";
    c.push_back({"compressed_truncated.pcd", cmp, "truncated"});
    std::string usz = h;
    put(usz, std::uint32_t(4));
    put(usz, std::uint32_t(4000000000u));
    usz += "abcd";
    c.push_back({"compressed_size.pcd", usz, "uncompressed bytes"});
    // Sizes consistent, payload garbage (back-references before the start of the output).
    std::string junk = h;
    std::string payload(40, '\xff');
    put(junk, std::uint32_t(payload.size()));
    put(junk, std::uint32_t(120));
    junk += payload;
    c.push_back({"compressed_junk.pcd", junk, "corrupted"});
    c.push_back({"compressed_nosize.pcd", h + "ab", "8-byte size header"});
    std::string pad = pcdHeader(kBinFields, kBinSizes, kBinTypes, kBinCounts, 1, "binary_compressed");
    put(pad, std::uint32_t(33));
    put(pad, std::uint32_t(29));
    pad += std::string(33, '\0');
    c.push_back({"compressed_padding.pcd", pad, "padding field"});
  }
  c.push_back({"not_ply.ply", "plx\nformat ascii 1.0\n", "not a PLY file"});
  c.push_back({"ply_noend.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", "no end_header"});
  c.push_back({"ply_novertex.ply", "ply\nformat ascii 1.0\nelement face 0\nend_header\n", "no 'vertex' element"});
  c.push_back({"ply_type.ply",
               "ply\nformat ascii 1.0\nelement vertex 1\nproperty float3 x\nend_header\n", "unknown property type"});
  c.push_back({"ply_huge.ply",
               "ply\nformat binary_little_endian 1.0\nelement vertex 99999999\nproperty float x\nproperty float y\n"
               "property float z\nend_header\nabcdefghijkl",
               "truncated"});
  c.push_back({"ply_truncated.ply",
               "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
               "end_header\n1 2 3\n4 5 6\n1 2",
               "truncated"});
  c.push_back({"ply_list_before.ply",
               std::string("ply\nformat binary_little_endian 1.0\nelement g 1\nproperty list uchar int i\n"
                           "element vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n") +
                   "\xff" + "abc",
               "truncated"});
  c.push_back({"ply_vertex_list.ply",
               "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
               "property list uchar float n\nend_header\n1 2 3 0\n",
               "is a list"});
  c.push_back({"kitti_odd.bin", std::string(33, '\0'), "16 bytes"});
  {
    std::string mm;
    for (int i = 0; i < 10; ++i) {
      put(mm, 12000.0f + float(i));
      put(mm, 3000.0f);
      put(mm, -1500.0f);
      put(mm, 0.0f);
    }
    c.push_back({"millimetres.bin", mm, "millimetres"});
  }
  c.push_back({"scan.xyz", "1 2 3\n", "unsupported extension"});
  return c;
}

TEST(PointFileMalformed, EveryCaseGivesANamedDataError) {
  const auto cases = badCases();
  EXPECT_GE(cases.size(), 30u);
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string path = writeFile(c.name, c.bytes);
    const std::string msg = expectDataError([&] { readPointFile(path); }, path);
    EXPECT_NE(msg.find(c.phrase), std::string::npos) << "message: " << msg;
  }
}

TEST(PointFileMalformed, MissingFileAndDirectory) {
  const std::string missing = (tempDir() / "nope.pcd").string();
  EXPECT_NE(expectDataError([&] { readPointFile(missing); }, missing).find("not found"), std::string::npos);
  const std::string dir = (tempDir() / "adir.pcd").string();
  fs::create_directories(dir);
  EXPECT_NE(expectDataError([&] { readPointFile(dir); }, dir).find("directory"), std::string::npos);
}

// Every prefix length and random byte corruptions of valid files: either a Scan or a rigcal::Error.
TEST(PointFileMalformed, TruncationsAndCorruptionsNeverCrash) {
  Scan scan;
  scan.points.resize(3, 40);
  for (int i = 0; i < 40; ++i) {
    scan.points.col(i) << float(i), 1.0f, 2.0f;
    scan.intensity.push_back(float(i));
    scan.time_s.push_back(0.001f * float(i));
    scan.label.push_back(i);
  }
  std::vector<std::string> files;
  for (auto [enc, name] : {std::pair{PcdEncoding::kAscii, "f_a.pcd"}, {PcdEncoding::kBinary, "f_b.pcd"},
                           {PcdEncoding::kBinaryCompressed, "f_c.pcd"}}) {
    files.push_back((tempDir() / name).string());
    writePcd(files.back(), scan, enc);
  }
  files.push_back((tempDir() / "f_b.ply").string());
  writePly(files.back(), scan, true);
  files.push_back((tempDir() / "f_a.ply").string());
  writePly(files.back(), scan, false);
  std::mt19937 rng(11);
  int errors = 0, reads = 0;
  for (const std::string& f : files) {
    const std::string bytes = readBytes(f);
    const std::string ext = fs::path(f).extension().string();
    auto attempt = [&](const std::string& b) {
      const std::string p = writeFile("mut" + ext, b);
      try {
        readPointFile(p);
        ++reads;
      } catch (const Error& e) {
        ++errors;
        EXPECT_NE(std::string(e.what()).find(p), std::string::npos);
      }
    };
    for (std::size_t len = 0; len < bytes.size(); len += 1 + len / 16) attempt(bytes.substr(0, len));
    std::uniform_int_distribution<std::size_t> at(0, bytes.size() - 1);
    std::uniform_int_distribution<int> byte(0, 255);
    for (int k = 0; k < 80; ++k) {
      std::string b = bytes;
      for (int m = 0; m < 3; ++m) b[at(rng)] = static_cast<char>(byte(rng));
      attempt(b);
    }
  }
  EXPECT_GT(errors, 100);  // the truncations alone give more than 100
  EXPECT_GT(reads, 0);     // some corruptions only hit values
}

// Bad inputs through the binary (docs/reliability.md "Bad inputs", docs/errors.md): a table
// of broken captures and configs made in the test from a small simulated capture and from the real
// files of ../shared/data. Every row runs `rigcal calibrate` (or `check`) and asserts the documented
// exit code, an error message naming the offending file or key, a wall time under 10 s, no crash
// (the exit code is not a signal) and nothing written into OUT (absent, or an earlier OUT untouched).
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <ostream>
#include <map>
#include <regex>
#include <string>
#include <vector>

#include "support/cli.h"
#include "support/sim_capture.h"

namespace fs = std::filesystem;
using rigcal::test::run;
using rigcal::test::slurp;

namespace {

const std::string kShared = RIGCAL_SHARED_DATA_DIR;

std::string readBytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

void writeBytes(const fs::path& p, const std::string& bytes) {
  fs::remove(p);
  std::ofstream(p, std::ios::binary) << bytes;
}

std::string replaceFirst(std::string s, const std::string& from, const std::string& to) {
  const auto i = s.find(from);
  if (i != std::string::npos) s.replace(i, from.size(), to);
  return s;
}

// One simulated capture (room, 8 stops) and one field capture (ground only), shared by every row
// and every process of this binary (rigcal::test::cachedCapture); the rows work on symlinks to it.
struct Fixture {
  fs::path root;
  fs::path room, field;
  std::map<std::string, std::vector<fs::path>> files;  // room: lidar -> scan files, sorted
  std::string error;

  Fixture() {
    root = fs::temp_directory_path() / ("rigcal_bad_inputs_" + std::to_string(::getpid()));
    fs::remove_all(root);
    fs::create_directories(root);
    room = rigcal::test::cachedCapture("bad_inputs_room", "--scene room --stops 8 --sweep-angle-deg 140 --seed 5", &error);
    if (error.empty())
      field = rigcal::test::cachedCapture("bad_inputs_field", "--scene field --stops 8 --sweep-angle-deg 140 --seed 5", &error);
    if (!error.empty()) return;
    for (const auto& d : fs::directory_iterator(room / "sweep")) {
      if (!d.is_directory()) continue;
      auto& v = files[d.path().filename().string()];
      for (const auto& f : fs::directory_iterator(d.path())) v.push_back(f.path());
      std::sort(v.begin(), v.end());
    }
  }
  ~Fixture() { fs::remove_all(root); }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

// One row's working copy: sweep/<lidar>/ holds symlinks to the fixture's scans (cheap), config.yaml
// a copy of the fixture's; the row's setup breaks one thing.
struct Case {
  fs::path dir, sweep, config, out;
  std::string config_text;
  std::string args;     // extra calibrate arguments
  std::string command = "calibrate";

  // Replaces scan `index` of `lidar` by a real file with these bytes; returns its file name.
  std::string replaceScan(const std::string& lidar, std::size_t index, const std::string& bytes,
                          const std::string& ext = ".pcd") const {
    const fs::path original = fixture().files.at(lidar).at(index);
    fs::remove(sweep / lidar / original.filename());
    const fs::path p = sweep / lidar / (original.stem().string() + ext);
    writeBytes(p, bytes);
    return p.filename().string();
  }
  std::string scanBytes(const std::string& lidar, std::size_t index) const {
    return readBytes(fixture().files.at(lidar).at(index));
  }
  std::string scanName(const std::string& lidar, std::size_t index) const {
    return fixture().files.at(lidar).at(index).filename().string();
  }
};

struct Row {
  std::string name;
  int exit_code;
  /// Breaks the case; returns the text the error message must contain (a file name or key).
  std::function<std::string(Case&)> setup;
};

// gtest prints a parameter without a printer as its bytes (in every ctest name); the row's name
// and exit code say it.
void PrintTo(const Row& row, std::ostream* os) { *os << row.name << " (exit " << row.exit_code << ")"; }

std::string pcdAscii(const std::vector<std::string>& rows, const std::string& fields = "x y z") {
  std::string h = "# .PCD v0.7\nVERSION 0.7\nFIELDS " + fields + "\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " +
                  std::to_string(rows.size()) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
                  std::to_string(rows.size()) + "\nDATA ascii\n";
  for (const auto& r : rows) h += r + "\n";
  return h;
}

std::vector<std::string> repeated(const std::string& row, int n) { return std::vector<std::string>(n, row); }

std::string realPcd() { return readBytes(kShared + "/opencalib-3lidar/0001/left.pcd"); }  // binary_compressed
std::string realPly() { return readBytes(kShared + "/hdl32-pair/source.ply"); }           // binary little endian
std::string realAsciiPly() { return readBytes(kShared + "/bunny/bun000.ply"); }           // ascii

std::vector<Row> rows() {
  std::vector<Row> r;
  // --- point files: simulated PCD binary ---
  r.push_back({"pcd_truncated_body", 2, [](Case& c) {
                 const std::string b = c.scanBytes("left", 2);
                 return c.replaceScan("left", 2, b.substr(0, b.size() / 2));
               }});
  r.push_back({"pcd_zero_size", 2, [](Case& c) { return c.replaceScan("right", 1, ""); }});
  r.push_back({"pcd_header_only", 2, [](Case& c) {
                 const std::string b = c.scanBytes("rear", 3);
                 return c.replaceScan("rear", 3, b.substr(0, b.find("DATA binary") + 12));
               }});
  r.push_back({"pcd_corrupted_fields_line", 2, [](Case& c) {
                 return c.replaceScan("top", 4, replaceFirst(c.scanBytes("top", 4), "FIELDS x y z", "FIELDS x y"));
               }});
  r.push_back({"pcd_garbage_header", 2, [](Case& c) {
                 std::string b = c.scanBytes("left", 5);
                 for (std::size_t i = 0; i < 60; ++i) b[i] = static_cast<char>(0xA5 ^ i);
                 return c.replaceScan("left", 5, b);
               }});
  r.push_back({"pcd_huge_points_count", 2, [](Case& c) {
                 std::string b = c.scanBytes("right", 2);
                 const std::regex w("WIDTH [0-9]+"), p("POINTS [0-9]+");
                 b = std::regex_replace(b, w, "WIDTH 4000000000", std::regex_constants::format_first_only);
                 b = std::regex_replace(b, p, "POINTS 4000000000", std::regex_constants::format_first_only);
                 return c.replaceScan("right", 2, b);
               }});
  r.push_back({"pcd_width_height_mismatch", 2, [](Case& c) {
                 return c.replaceScan("rear", 1, replaceFirst(c.scanBytes("rear", 1), "HEIGHT 1", "HEIGHT 3"));
               }});
  r.push_back({"pcd_wrong_field_type", 2, [](Case& c) {
                 // x y z declared as 1-byte unsigned: not coordinates
                 return c.replaceScan("left", 3, replaceFirst(c.scanBytes("left", 3), "SIZE 4 4 4", "SIZE 1 1 1"));
               }});
  r.push_back({"pcd_unknown_data_encoding", 2, [](Case& c) {
                 return c.replaceScan("top", 2, replaceFirst(c.scanBytes("top", 2), "DATA binary", "DATA binery"));
               }});
  r.push_back({"pcd_ascii_non_number", 2, [](Case& c) {
                 auto rows = repeated("1.5 2.0 0.5", 300);
                 rows[120] = "1.5 abc 0.5";
                 return c.replaceScan("right", 4, pcdAscii(rows));
               }});
  r.push_back({"pcd_ascii_all_nan", 2, [](Case& c) { return c.replaceScan("left", 1, pcdAscii(repeated("nan nan nan", 500))); }});
  r.push_back({"pcd_ascii_all_inf", 2, [](Case& c) { return c.replaceScan("rear", 2, pcdAscii(repeated("inf -inf inf", 500))); }});
  r.push_back({"pcd_empty_cloud", 2, [](Case& c) { return c.replaceScan("left", 4, pcdAscii({})); }});
  r.push_back({"pcd_ranges_in_millimetres", 2, [](Case& c) {
                 auto rows = repeated("", 0);
                 for (int i = 0; i < 400; ++i)
                   rows.push_back(std::to_string(3000 + 10 * i) + " " + std::to_string(-2000 + 7 * i) + " 500");
                 return c.replaceScan("top", 3, pcdAscii(rows));
               }});
  r.push_back({"pcd_too_few_valid_points", 2, [](Case& c) { return c.replaceScan("right", 5, pcdAscii(repeated("4 1 0.5", 20))); }});
  // --- point files: real data of ../shared/data ---
  r.push_back({"real_pcd_truncated", 2, [](Case& c) {
                 const std::string b = realPcd();
                 return c.replaceScan("left", 6, b.substr(0, b.size() * 2 / 3));
               }});
  r.push_back({"real_pcd_compressed_size_corrupted", 2, [](Case& c) {
                 std::string b = realPcd();
                 const std::size_t body = b.find("DATA binary_compressed\n") + 23;
                 for (int i = 0; i < 4; ++i) b[body + i] = '\xff';  // compressed size 4 GiB - 1
                 return c.replaceScan("right", 6, b);
               }});
  r.push_back({"real_ply_truncated", 2, [](Case& c) {
                 const std::string b = realPly();
                 return c.replaceScan("rear", 4, b.substr(0, b.size() / 3), ".ply");
               }});
  r.push_back({"real_ply_huge_vertex_count", 2, [](Case& c) {
                 return c.replaceScan("left", 7, replaceFirst(realPly(), "element vertex 69792", "element vertex 999999999999"),
                                      ".ply");
               }});
  r.push_back({"real_ply_unknown_format", 2, [](Case& c) {
                 return c.replaceScan("top", 5, replaceFirst(realPly(), "binary_little_endian", "binary_middle_endian"), ".ply");
               }});
  r.push_back({"real_ply_string_property", 2, [](Case& c) {
                 return c.replaceScan("right", 7, replaceFirst(realPly(), "property float y", "property string y"), ".ply");
               }});
  r.push_back({"real_ascii_ply_bad_token", 2, [](Case& c) {
                 const std::string b = realAsciiPly();
                 const std::size_t body = b.find('\n', b.find("end_header")) + 1;  // CRLF header
                 std::string broken = b.substr(0, body) + "0.1 zz 0.3\n" + b.substr(b.find('\n', body) + 1);
                 return c.replaceScan("rear", 5, broken, ".ply");
               }});
  r.push_back({"kitti_bin_partial_record", 2, [](Case& c) { return c.replaceScan("left", 0, std::string(16 * 50 + 7, '\0'), ".bin"); }});
  // --- sweep directory ---
  r.push_back({"missing_lidar_folder", 2, [](Case& c) {
                 fs::remove_all(c.sweep / "rear");
                 return std::string("rear");
               }});
  r.push_back({"empty_lidar_folder", 2, [](Case& c) {
                 fs::remove_all(c.sweep / "left");
                 fs::create_directory(c.sweep / "left");
                 return std::string("left");
               }});
  r.push_back({"scan_name_not_a_stamp", 2, [](Case& c) {
                 fs::rename(c.sweep / "right" / c.scanName("right", 3), c.sweep / "right" / "scan_0003.pcd");
                 return std::string("scan_0003.pcd");
               }});
  r.push_back({"duplicate_stamp", 2, [](Case& c) {
                 const std::string n = c.scanName("left", 2);
                 fs::copy_file(fixture().files.at("left").at(2), c.sweep / "left" / (fs::path(n).stem().string() + ".ply"));
                 return fs::path(n).stem().string();
               }});
  r.push_back({"config_lidar_wrong_type", 1, [](Case& c) {
                 c.config_text += "threads: [2]\n";
                 return std::string("threads");
               }});
  r.push_back({"folder_named_like_a_scan", 2, [](Case& c) {
                 fs::create_directory(c.sweep / "top" / "1000000099000000000.pcd");
                 return std::string("1000000099000000000.pcd");
               }});
  r.push_back({"symlink_loop", 2, [](Case& c) {
                 fs::create_symlink(c.sweep / "left" / "1000000099000000001.pcd", c.sweep / "left" / "1000000099000000002.pcd");
                 fs::create_symlink(c.sweep / "left" / "1000000099000000002.pcd", c.sweep / "left" / "1000000099000000001.pcd");
                 return std::string("100000009900000000");
               }});
  r.push_back({"broken_symlink", 2, [](Case& c) {
                 fs::create_symlink(c.dir / "nowhere.pcd", c.sweep / "right" / "1000000099000000000.pcd");
                 return std::string("1000000099000000000.pcd");
               }});
  r.push_back({"unreadable_file", 2, [](Case& c) {
                 const std::string n = c.replaceScan("left", 4, c.scanBytes("left", 4));
                 ::chmod((c.sweep / "left" / n).c_str(), 0);
                 return n;
               }});
  r.push_back({"lidar_on_another_clock", 2, [](Case& c) {
                 // every scan of `rear` 1000 s late: no keyframe has a rear scan near it
                 for (const auto& f : fixture().files.at("rear")) {
                   fs::remove(c.sweep / "rear" / f.filename());
                   fs::create_symlink(f, c.sweep / "rear" / (std::to_string(std::stoll(f.stem().string()) + 1'000'000'000'000LL) + ".pcd"));
                 }
                 return std::string("rear");
               }});
  // --- poses.txt ---
  r.push_back({"poses_non_monotonic", 2, [](Case& c) {
                 auto poses = rigcal::test::groundTruthPoses((fixture().room / "ground_truth.yaml").string());
                 std::swap(poses[3], poses[4]);
                 fs::remove(c.sweep / "poses.txt");
                 rigcal::writeTumPoses((c.sweep / "poses.txt").string(), poses);
                 return std::string("poses.txt");
               }});
  r.push_back({"poses_duplicate_stamp", 2, [](Case& c) {
                 auto poses = rigcal::test::groundTruthPoses((fixture().room / "ground_truth.yaml").string());
                 poses[5].stamp_ns = poses[4].stamp_ns;
                 fs::remove(c.sweep / "poses.txt");
                 rigcal::writeTumPoses((c.sweep / "poses.txt").string(), poses);
                 return std::string("poses.txt");
               }});
  r.push_back({"base_scan_without_pose", 2, [](Case& c) {
                 // poses end after the first stops: the later base scans (keyframes) have none
                 auto poses = rigcal::test::groundTruthPoses((fixture().room / "ground_truth.yaml").string());
                 poses.resize(8);
                 fs::remove(c.sweep / "poses.txt");
                 rigcal::writeTumPoses((c.sweep / "poses.txt").string(), poses);
                 return std::string("poses.txt");
               }});
  r.push_back({"poses_malformed_line", 2, [](Case& c) {
                 std::string t = readBytes(c.sweep / "poses.txt");
                 t += "1000000009.0 1 2 three 0 0 0 1\n";
                 writeBytes(c.sweep / "poses.txt", t);
                 return std::string("poses.txt");
               }});
  // --- config ---
  r.push_back({"config_unknown_key", 1, [](Case& c) {
                 c.config_text += "keyframes: {angle_degs: 10}\n";
                 return std::string("angle_degs");
               }});
  r.push_back({"config_wrong_type", 1, [](Case& c) {
                 c.config_text += "keyframes: {angle_deg: ten}\n";
                 return std::string("angle_deg");
               }});
  r.push_back({"config_out_of_range", 1, [](Case& c) {
                 c.config_text = replaceFirst(c.config_text, "capture: {mode: sweep}", "capture: {mode: sweep, min_valid_points: -5}");
                 return std::string("min_valid_points");
               }});
  r.push_back({"config_negative_noise", 1, [](Case& c) {
                 c.config_text = replaceFirst(c.config_text, "range_sigma_m: 0.015", "range_sigma_m: -0.015");
                 return std::string("range_sigma_m");
               }});
  r.push_back({"config_bad_time_unit", 1, [](Case& c) {
                 c.config_text = replaceFirst(c.config_text, "capture: {mode: sweep}", "capture: {mode: sweep, time_unit: fortnights}");
                 return std::string("time_unit");
               }});
  r.push_back({"config_base_lidar_not_listed", 1, [](Case& c) {
                 c.config_text = replaceFirst(c.config_text, "base_lidar: top", "base_lidar: roof");
                 return std::string("base_lidar");
               }});
  r.push_back({"config_yaml_syntax", 1, [](Case& c) {
                 c.config_text += "lidars: [top, {\n";
                 return std::string("config.yaml");
               }});
  r.push_back({"config_zero_size", 1, [](Case& c) {
                 c.config_text.clear();
                 return std::string("config.yaml");
               }});
  r.push_back({"config_data_missing_folder", 2, [](Case& c) {
                 c.config_text = replaceFirst(c.config_text, "data: sweep/", "data: swep/");
                 return std::string("swep");
               }});
  r.push_back({"config_data_wrong_folder", 2, [](Case& c) {
                 // `data` points at a folder holding something else
                 fs::create_directories(c.dir / "logs" / "can");
                 fs::create_directories(c.dir / "logs" / "gps");
                 c.config_text = replaceFirst(c.config_text, "data: sweep/", "data: logs/");
                 return std::string("logs");
               }});
  r.push_back({"data_option_missing_folder", 2, [](Case& c) {
                 c.args = "--data " + (c.dir / "absent").string();
                 return std::string("absent");
               }});
  // --- regression baseline (calibrate --baseline) ---
  r.push_back({"baseline_missing", 2, [](Case& c) {
                 c.args = "--baseline " + (c.dir / "nightly" / "results.yaml").string();
                 return std::string("nightly/results.yaml");
               }});
  r.push_back({"baseline_not_results", 2, [](Case& c) {
                 writeBytes(c.dir / "base.yaml", "status: ok\nlidars: [1, 2\n");
                 c.args = "--baseline " + (c.dir / "base.yaml").string();
                 return std::string("base.yaml");
               }});
  // --- degenerate scene: the field capture (ground only) cannot constrain the extrinsics ---
  r.push_back({"field_capture_not_sufficient", 3, [](Case& c) {
                 c.command = "check";
                 return std::string("NOT sufficient");
               }});
  return r;
}

class BadInput : public ::testing::TestWithParam<Row> {};

std::string errorLines(const std::string& log) {
  std::string out;
  std::istringstream is(log);
  std::string line;
  while (std::getline(is, line))
    if (line.find("error") != std::string::npos) out += line + "\n";
  return out;
}

TEST_P(BadInput, ExitCodeMessageTimeAndNoOutput) {
  Fixture& fx = fixture();
  ASSERT_TRUE(fx.error.empty()) << fx.error;
  const Row& row = GetParam();
  if (row.name == "unreadable_file" && ::geteuid() == 0) {
    std::cout << "[ SKIPPED  ] unreadable_file: running as root, which reads a mode-000 file anyway "
                 "(the guard is exercised only as an ordinary user)\n";
    GTEST_SKIP() << "running as root: chmod 000 does not make a file unreadable";
  }
  const bool degenerate = row.name.rfind("field_", 0) == 0;
  const fs::path source = degenerate ? fx.field : fx.room;
  Case c;
  c.dir = fx.root / "cases" / row.name;
  fs::remove_all(c.dir);
  c.sweep = c.dir / "sweep";
  c.config = c.dir / "config.yaml";
  c.out = c.dir / "out";
  for (const auto& d : fs::directory_iterator(source / "sweep")) {
    const fs::path dst = c.sweep / d.path().filename();
    if (d.is_directory()) {
      fs::create_directories(dst);
      for (const auto& f : fs::directory_iterator(d.path())) fs::create_symlink(f.path(), dst / f.path().filename());
    } else {
      fs::create_directories(c.sweep);
      fs::copy_file(d.path(), dst);
    }
  }
  c.config_text = readBytes(source / "config.yaml");
  const std::string needle = row.setup(c);
  writeBytes(c.config, c.config_text);

  // Every other row has an earlier OUT that must stay as it was.
  const bool earlier_out = std::hash<std::string>{}(row.name) % 2 == 0;
  if (earlier_out) {
    fs::create_directories(c.out);
    writeBytes(c.out / "results.yaml", "earlier good results\n");
  }
  const std::string log = (c.dir / "run.log").string();
  std::string args = c.command + " --config " + c.config.string() + " --threads 1 ";
  if (c.command == "calibrate") args += "--out " + c.out.string() + " ";
  args += c.args;
  const auto t0 = std::chrono::steady_clock::now();
  const int code = run(args, log);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string text = slurp(log);
  std::cout << "  " << row.name << ": exit " << code << " in " << seconds << " s: " << errorLines(text);

  EXPECT_GE(code, 0) << "killed by a signal\n" << text;
  EXPECT_EQ(code, row.exit_code) << text;
  EXPECT_LT(seconds, 10.0) << text;
  const std::string where = row.exit_code == 3 ? text : errorLines(text);
  EXPECT_NE(where.find(needle), std::string::npos) << "the message does not name '" << needle << "':\n" << text;
  if (earlier_out) {
    EXPECT_EQ(readBytes(c.out / "results.yaml"), "earlier good results\n");
    std::size_t entries = 0;
    for (const auto& e : fs::directory_iterator(c.out)) entries += e.path().filename() != "";
    EXPECT_EQ(entries, 1u) << "OUT changed";
  } else {
    EXPECT_FALSE(fs::exists(c.out)) << "OUT written";
  }
  for (const auto& e : fs::directory_iterator(c.dir))
    EXPECT_EQ(e.path().filename().string().find("out.tmp"), std::string::npos) << "temporary folder left: " << e.path();
  // Keep the case folder only when the row failed (for inspection).
  if (!HasFailure()) {
    std::error_code ec;
    fs::permissions(c.dir, fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(c.dir, ec);
  }
}

INSTANTIATE_TEST_SUITE_P(Table, BadInput, ::testing::ValuesIn(rows()),
                         [](const ::testing::TestParamInfo<Row>& i) { return i.param.name; });

TEST(BadInputTable, HasAtLeastThirtyCountedRows) {
  const auto r = rows();
  std::size_t counted = r.size();
  if (::geteuid() == 0) --counted;  // unreadable_file is skipped as root
  EXPECT_GE(counted, 30u);
}

}  // namespace

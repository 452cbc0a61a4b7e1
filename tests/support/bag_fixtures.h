// The bag fixtures of tests/fixtures/write_bags.py (written by independent Python packages) and the
// values they must decode to. The bag_fixtures CTest fixture writes them before the test_bag_*
// tests; a test binary run on its own writes them here once. A missing Python package FAILS the
// test with the writer's message (scripts/install-test-deps.sh installs them).
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace rigcal::test {

struct ExpectedPoint {
  double x, y, z, intensity, time_s, true_time_s;
};
struct ExpectedMessage {
  std::string topic;
  std::int64_t log_time_ns = 0, stamp_ns = 0;
  std::vector<ExpectedPoint> points;
};
struct ExpectedBag {
  std::map<std::string, std::pair<std::string, std::uint64_t>> topics;  ///< name -> (type, count)
  std::vector<ExpectedMessage> messages;                                ///< in write order
};

/// A fixture directory written by tests/fixtures/<writer> (one of the Python writers), written
/// if absent (recognised by its expected.txt); an empty string after a FAIL. The writer fills a
/// directory of this process's own that is then renamed into place, so test binaries run in
/// parallel (ctest -j) never write into one directory together: the first rename wins and the
/// others use its result.
inline std::string writtenFixtureDir(const std::string& dir_path, const std::string& writer) {
  namespace fs = std::filesystem;
  const fs::path dir = dir_path;
  if (fs::exists(dir / "expected.txt")) return dir.string();
  const fs::path mine = dir.string() + ".writing." + std::to_string(::getpid());
  std::error_code ec;
  fs::remove_all(mine, ec);
  const std::string cmd = std::string(RIGCAL_PYTHON) + " " + RIGCAL_SOURCE_DIR + "/tests/fixtures/" + writer + " " +
                          mine.string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  if (rc == 0 && fs::exists(mine / "expected.txt")) {
    if (fs::exists(dir) && !fs::exists(dir / "expected.txt")) fs::remove_all(dir, ec);  // an interrupted writer's
    fs::rename(mine, dir, ec);  // fails when another process renamed its copy first
  }
  fs::remove_all(mine, ec);
  if (!fs::exists(dir / "expected.txt")) {
    ADD_FAILURE() << "the fixture writer " << writer << " failed (exit " << rc << "): `" << cmd
                  << "`; install its Python packages with scripts/install-test-deps.sh";
    return {};
  }
  return dir.string();
}

/// The bag fixture directory (tests/fixtures/write_bags.py).
inline std::string bagFixtureDir() { return writtenFixtureDir(RIGCAL_BAG_FIXTURES, "write_bags.py"); }

inline ExpectedBag readExpected(const std::string& dir) {
  ExpectedBag e;
  std::ifstream in(dir + "/expected.txt");
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string tag;
    s >> tag;
    if (tag == "topic") {
      std::string name, type;
      std::uint64_t n = 0;
      s >> name >> type >> n;
      e.topics[name] = {type, n};
    } else if (tag == "msg") {
      ExpectedMessage m;
      std::size_t n = 0;
      s >> m.topic >> m.log_time_ns >> m.stamp_ns >> n;
      e.messages.push_back(std::move(m));
    } else if (tag == "p") {
      std::string v[6];
      for (auto& x : v) s >> x;
      ExpectedPoint p{std::strtod(v[0].c_str(), nullptr), std::strtod(v[1].c_str(), nullptr),
                      std::strtod(v[2].c_str(), nullptr), std::strtod(v[3].c_str(), nullptr),
                      std::strtod(v[4].c_str(), nullptr), std::strtod(v[5].c_str(), nullptr)};
      e.messages.back().points.push_back(p);
    }
  }
  return e;
}

inline std::string fileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace rigcal::test

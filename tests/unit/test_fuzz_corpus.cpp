// The fuzz seed corpora (tests/fuzz/corpus, written by tests/fuzz/make_corpus.py) replayed in the
// ordinary test build: every seed is a file the readers accept (so fuzzing starts deep inside the
// parsers), and every reproducer under tests/fuzz/corpus/regressions (inputs that once crashed a
// parser) now gives a rigcal::Error and nothing worse.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "rigcal/io/config.h"
#include "rigcal/core/error.h"
#include "rigcal/io/point_file.h"

using namespace rigcal;
namespace fs = std::filesystem;

namespace {

const fs::path kCorpus = fs::path(RIGCAL_SOURCE_DIR) / "tests" / "fuzz" / "corpus";

std::string bytesOf(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::vector<fs::path> filesIn(const fs::path& dir) {
  std::vector<fs::path> out;
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file()) out.push_back(e.path());
  return out;
}

}  // namespace

TEST(FuzzCorpus, PointFileSeedsAreRead) {
  for (const char* kind : {"pcd", "ply"}) {
    const auto files = filesIn(kCorpus / kind);
    ASSERT_GE(files.size(), 4u) << kind;
    for (const auto& f : files) {
      PointFileResult r;
      ASSERT_NO_THROW(r = readPointBytes(bytesOf(f), f.string())) << f;
      EXPECT_EQ(r.stats.points_read, f.filename() == "empty.pcd" ? 0u : 6u) << f;
      // The same bytes through the file path give the same points.
      EXPECT_EQ(readPointFile(f.string()).scan.points, r.scan.points) << f;
    }
  }
}

TEST(FuzzCorpus, ConfigSeedsParse) {
  const auto files = filesIn(kCorpus / "config");
  ASSERT_GE(files.size(), 3u);
  for (const auto& f : files) EXPECT_NO_THROW(parseConfig(bytesOf(f), f.string(), "/tmp")) << f;
}

TEST(FuzzCorpus, RegressionInputsGiveErrors) {
  for (const auto& f : filesIn(kCorpus / "regressions")) {
    const std::string name = f.filename().string();
    const std::string bytes = bytesOf(f);
    if (f.extension() == ".yaml")
      EXPECT_THROW(parseConfig(bytes, name, "/tmp"), Error) << f;
    else
      EXPECT_THROW(readPointBytes(bytes, name), Error) << f;
  }
}

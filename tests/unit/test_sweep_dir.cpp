// Sweep directory listing and its guards: each bad layout gives a rigcal::Error naming the folder or file.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "rigcal/core/error.h"
#include "rigcal/io/sweep_dir.h"

using namespace rigcal;
namespace fs = std::filesystem;

namespace {

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("rigcal_test_sweep_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void touch(const fs::path& p, const std::string& bytes = "x") {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << bytes;
}

std::string errorOf(const std::string& root, const std::vector<std::string>& names) {
  try {
    listSweepDirectory(root, names);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kData);
    return e.what();
  }
  ADD_FAILURE() << "no error for " << root;
  return {};
}

}  // namespace

TEST(SweepDir, ListsSortedScansPerLidarAndPoses) {
  const fs::path root = freshDir("good");
  touch(root / "top" / "2000.pcd");
  touch(root / "top" / "1000.pcd");
  touch(root / "top" / "10.ply");
  touch(root / "top" / "notes.txt");
  touch(root / "top" / ".hidden.pcd");
  touch(root / "left" / "1500.bin");
  touch(root / "poses.txt", "0 0 0 0 0 0 0 1\n");
  const SweepListing s = listSweepDirectory(root.string(), {"top", "left"});
  ASSERT_EQ(s.lidars.size(), 2u);
  EXPECT_EQ(s.lidars[0].name, "top");
  ASSERT_EQ(s.lidars[0].files.size(), 3u);
  EXPECT_EQ(s.lidars[0].files[0].stamp_ns, 10);
  EXPECT_EQ(s.lidars[0].files[1].stamp_ns, 1000);
  EXPECT_EQ(s.lidars[0].files[2].stamp_ns, 2000);
  EXPECT_EQ(fs::path(s.lidars[0].files[2].path).filename(), "2000.pcd");
  EXPECT_EQ(s.lidars[1].files.at(0).stamp_ns, 1500);
  EXPECT_EQ(s.poses_path, (root / "poses.txt").string());
  EXPECT_EQ(s.ignored.size(), 2u);
}

TEST(SweepDir, StampFileNames) {
  std::int64_t s = 0;
  EXPECT_TRUE(parseStampFileName("1700000000123456789.pcd", &s));
  EXPECT_EQ(s, 1700000000123456789LL);
  EXPECT_FALSE(parseStampFileName("scan_001.pcd", &s));
  EXPECT_FALSE(parseStampFileName("-5.pcd", &s));
  EXPECT_FALSE(parseStampFileName("1.5.pcd", &s));
  EXPECT_FALSE(parseStampFileName("99999999999999999999.pcd", &s));  // > int64
  EXPECT_FALSE(parseStampFileName(".pcd", &s));
}

TEST(SweepDir, Guards) {
  {
    const fs::path root = freshDir("missing") / "nope";
    const std::string m = errorOf(root.string(), {"top"});
    EXPECT_NE(m.find("does not exist"), std::string::npos) << m;
    EXPECT_NE(m.find(root.string()), std::string::npos) << m;
  }
  {
    const fs::path root = freshDir("file");
    touch(root / "f");
    EXPECT_NE(errorOf((root / "f").string(), {"top"}).find("found a file"), std::string::npos);
  }
  {  // wrong folder: none of the lidars present
    const fs::path root = freshDir("wrong");
    fs::create_directories(root / "images");
    const std::string m = errorOf(root.string(), {"top", "left"});
    EXPECT_NE(m.find("right folder"), std::string::npos) << m;
    EXPECT_NE(m.find("images"), std::string::npos) << m;
  }
  {  // one lidar folder missing
    const fs::path root = freshDir("onemissing");
    touch(root / "top" / "1.pcd");
    const std::string m = errorOf(root.string(), {"top", "left"});
    EXPECT_NE(m.find((root / "left").string()), std::string::npos) << m;
    EXPECT_NE(m.find("missing"), std::string::npos) << m;
  }
  {  // empty lidar folder
    const fs::path root = freshDir("empty");
    touch(root / "top" / "1.pcd");
    fs::create_directories(root / "left");
    touch(root / "left" / "readme.md");
    const std::string m = errorOf(root.string(), {"top", "left"});
    EXPECT_NE(m.find("holds no scan file"), std::string::npos) << m;
  }
  {  // non-numeric name
    const fs::path root = freshDir("names");
    touch(root / "top" / "scan_0001.pcd");
    const std::string m = errorOf(root.string(), {"top"});
    EXPECT_NE(m.find("scan_0001.pcd"), std::string::npos) << m;
    EXPECT_NE(m.find("nanoseconds"), std::string::npos) << m;
  }
  {  // duplicate stamp through a leading zero or a second format
    const fs::path root = freshDir("dup");
    touch(root / "top" / "123.pcd");
    touch(root / "top" / "0123.ply");
    const std::string m = errorOf(root.string(), {"top"});
    EXPECT_NE(m.find("duplicate stamp 123"), std::string::npos) << m;
  }
  {  // broken symlink and symlink loop
    const fs::path root = freshDir("links");
    fs::create_directories(root / "top");
    fs::create_symlink(root / "top" / "nowhere.pcd", root / "top" / "5.pcd");
    EXPECT_NE(errorOf(root.string(), {"top"}).find("5.pcd"), std::string::npos);
    fs::remove(root / "top" / "5.pcd");
    fs::create_symlink(root / "top" / "7.pcd", root / "top" / "6.pcd");
    fs::create_symlink(root / "top" / "6.pcd", root / "top" / "7.pcd");
    const std::string m = errorOf(root.string(), {"top"});
    EXPECT_TRUE(m.find("6.pcd") != std::string::npos || m.find("7.pcd") != std::string::npos) << m;
  }
  if (::geteuid() != 0) {  // unreadable file (root reads everything)
    const fs::path root = freshDir("perm");
    touch(root / "top" / "9.pcd");
    fs::permissions(root / "top" / "9.pcd", fs::perms::none);
    const std::string m = errorOf(root.string(), {"top"});
    EXPECT_NE(m.find("cannot be opened"), std::string::npos) << m;
    fs::permissions(root / "top" / "9.pcd", fs::perms::owner_all);
  }
}

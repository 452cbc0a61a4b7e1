// TUM pose files: exact nanosecond stamps, round trip, and line-numbered errors.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "rigcal/core/error.h"
#include "rigcal/io/tum_poses.h"

using namespace rigcal;
namespace fs = std::filesystem;

namespace {
std::string writeText(const std::string& name, const std::string& text) {
  const fs::path d = fs::temp_directory_path() / ("rigcal_test_tum_" + std::to_string(::getpid()));
  fs::create_directories(d);
  std::ofstream(d / name) << text;
  return (d / name).string();
}

std::string errorOf(const std::string& path) {
  try {
    readTumPoses(path);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kData);
    return e.what();
  }
  ADD_FAILURE() << "no error for " << path;
  return {};
}
}  // namespace

TEST(TumPoses, StampText) {
  std::int64_t ns = 0;
  ASSERT_TRUE(parseStampSeconds("1700000000.123456789", &ns));
  EXPECT_EQ(ns, 1700000000123456789LL);
  ASSERT_TRUE(parseStampSeconds("12", &ns));
  EXPECT_EQ(ns, 12000000000LL);
  ASSERT_TRUE(parseStampSeconds("0.0000000015", &ns));  // rounds on the tenth decimal
  EXPECT_EQ(ns, 2);
  ASSERT_TRUE(parseStampSeconds("-0.5", &ns));
  EXPECT_EQ(ns, -500000000LL);
  ASSERT_TRUE(parseStampSeconds("1.5e2", &ns));
  EXPECT_EQ(ns, 150000000000LL);
  EXPECT_FALSE(parseStampSeconds("abc", &ns));
  EXPECT_FALSE(parseStampSeconds("1.2.3", &ns));
  EXPECT_FALSE(parseStampSeconds(".", &ns));
  for (std::int64_t v : {0LL, 1LL, 999999999LL, 1700000000123456789LL, -500000000LL, -1LL}) {
    ASSERT_TRUE(parseStampSeconds(formatStampSeconds(v), &ns)) << v;
    EXPECT_EQ(ns, v);
  }
}

TEST(TumPoses, RoundTripRandomPoses) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<StampedPose> poses;
  for (int i = 0; i < 50; ++i) {
    StampedPose p;
    p.stamp_ns = 1700000000000000000LL + 100'000'123LL * i;
    p.T_W_B = makeSE3(expSO3(Vec3(n(rng), n(rng), n(rng))), Vec3(10 * n(rng), 10 * n(rng), n(rng)));
    poses.push_back(p);
  }
  const std::string path = writeText("round.txt", "");
  writeTumPoses(path, poses);
  const auto back = readTumPoses(path);
  ASSERT_EQ(back.size(), poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(back[i].stamp_ns, poses[i].stamp_ns);
    EXPECT_LT(rotationDistance(back[i].T_W_B, poses[i].T_W_B), 1e-8);
    EXPECT_LT(translationDistance(back[i].T_W_B, poses[i].T_W_B), 1e-8);
  }
}

TEST(TumPoses, CommentsAndQuaternionOrder) {
  // 90 deg about z: q = (0, 0, sin 45, cos 45) in x y z w order.
  const std::string path =
      writeText("q.txt", "# header\n\n1.0 1 2 3 0 0 0.7071067811865476 0.7071067811865476\n");
  const auto p = readTumPoses(path);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].stamp_ns, 1000000000LL);
  const Vec3 x = p[0].T_W_B * Vec3(1, 0, 0);
  EXPECT_NEAR((x - Vec3(1, 3, 3)).norm(), 0.0, 1e-12);
}

TEST(TumPoses, LineNumberedErrors) {
  struct Case {
    std::string text, phrase;
  } cases[] = {
      {"1 0 0 0 0 0 0 1\n2 0 0 0 0 0 1\n", ":2: expected 8 values"},
      {"1 0 0 0 0 0 0 1\nx 0 0 0 0 0 0 1\n", ":2: stamp expects seconds"},
      {"# c\n1 0 0 zero 0 0 0 1\n", ":2: value 4 expects a finite number"},
      {"1 0 0 0 0 0 0 1\n2 0 0 nan 0 0 0 1\n", ":2: value 4"},
      {"1 0 0 0 0 0 0 2\n", ":1: quaternion"},
      {"1 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n", ":2: stamp 1 is a duplicate of the stamp on line 1"},
      {"2 0 0 0 0 0 0 1\n\n1 0 0 0 0 0 0 1\n", ":3: stamp 1 is before the stamp on line 1"},
      {"# only comments\n", ": no poses"},
  };
  int i = 0;
  for (const Case& c : cases) {
    const std::string path = writeText("bad" + std::to_string(i++) + ".txt", c.text);
    const std::string m = errorOf(path);
    EXPECT_NE(m.find(path + c.phrase), std::string::npos) << m;
  }
  EXPECT_NE(errorOf("/nonexistent/poses.txt").find("cannot open"), std::string::npos);
}

// Pose topics (rigcal/io/bag/pose_messages.h): geometry_msgs/PoseStamped and nav_msgs/Odometry
// written by independent Python writers (tests/fixtures/write_pose_bags.py: `rosbags` messages in
// `mcap` MCAP files, little- and big-endian CDR, and a `rosbags` ROS 1 bag) decode to exactly the
// values written; stop detection with those poses as its motion (Capture::motion_poses, the
// `poses_topic:` key) finds every true still window of the profile, the same stops as the same
// poses given as base poses; a topic of another type is a named error.
#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "rigcal/core/error.h"
#include "rigcal/io/bag/pose_messages.h"
#include "rigcal/io/config.h"
#include "rigcal/io/load_capture.h"
#include "rigcal/pipeline/stop_detection.h"
#include "support/bag_fixtures.h"

using namespace rigcal;

namespace {

struct Expected {
  std::vector<std::pair<std::int64_t, std::array<double, 7>>> poses;
  std::vector<std::pair<std::int64_t, std::int64_t>> stops;
};

std::string fixtureDir() {
  return rigcal::test::writtenFixtureDir(std::string(RIGCAL_BAG_FIXTURES) + "_poses", "write_pose_bags.py");
}

Expected readExpected(const std::string& dir) {
  Expected e;
  std::ifstream in(dir + "/expected.txt");
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string tag;
    s >> tag;
    if (tag == "pose") {
      std::int64_t t = 0;
      std::array<double, 7> v{};
      s >> t;
      for (double& x : v) s >> x;
      e.poses.push_back({t, v});
    } else if (tag == "stop") {
      std::int64_t a = 0, b = 0;
      s >> a >> b;
      e.stops.push_back({a, b});
    }
  }
  return e;
}

class BagPoses : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override {
    dir_ = fixtureDir();
    ASSERT_FALSE(dir_.empty());
    expected_ = readExpected(dir_);
    ASSERT_EQ(expected_.poses.size(), 480u);
    ASSERT_EQ(expected_.stops.size(), 6u);
  }
  std::string path() const { return dir_ + "/" + GetParam(); }
  std::string dir_;
  Expected expected_;
};

}  // namespace

TEST_P(BagPoses, BothTypesDecodeToTheValuesWritten) {
  for (const char* topic : {"/pose", "/odom"}) {
    SCOPED_TRACE(topic);
    const std::vector<StampedPose> poses = bag::readBagPoses({path()}, topic);
    ASSERT_EQ(poses.size(), expected_.poses.size());
    for (std::size_t i = 0; i < poses.size(); ++i) {
      const auto& [stamp, v] = expected_.poses[i];
      EXPECT_EQ(poses[i].stamp_ns, stamp) << i;
      EXPECT_EQ(poses[i].T_W_B.translation(), Vec3(v[0], v[1], v[2])) << i;
      const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
      EXPECT_LT((poses[i].T_W_B.linear() - q.toRotationMatrix()).norm(), 1e-12) << i;
    }
  }
}

TEST_P(BagPoses, StopDetectionFromThePoseTopicFindsEveryStillWindow) {
  // Base scans every 100 ms over the profile (stamps only: the motion comes from the poses).
  Capture c;
  c.lidars.resize(1);
  c.lidars[0].name = "top";
  c.source = "test";
  const std::int64_t t0 = expected_.poses.front().first, t1 = expected_.poses.back().first;
  for (std::int64_t t = t0; t + 100'000'000 <= t1 + 10'000'000; t += 100'000'000) {
    Scan s;
    s.stamp_ns = t;
    c.lidars[0].scans.push_back(s);
  }
  c.motion_poses = bag::readBagPoses({path()}, "/odom");
  c.motion_poses_source = path() + " topic /odom";
  StopDetectionSettings sd;  // motion auto: the motion poses
  const StopDetection d = detectStops(c, sd);
  EXPECT_EQ(d.motion, "poses");
  ASSERT_EQ(d.stops.size(), expected_.stops.size());
  for (std::size_t j = 0; j < d.stops.size(); ++j) {
    EXPECT_GE(d.stops[j].from_ns, expected_.stops[j].first) << j;
    EXPECT_LE(d.stops[j].to_ns, expected_.stops[j].second) << j;
  }
  // The same poses as base poses (poses.txt) give the same stops.
  Capture b = c;
  b.base_poses = c.motion_poses;
  b.motion_poses.clear();
  const StopDetection db = detectStops(b, sd);
  ASSERT_EQ(db.stops.size(), d.stops.size());
  for (std::size_t j = 0; j < d.stops.size(); ++j) {
    EXPECT_EQ(db.stops[j].from_ns, d.stops[j].from_ns);
    EXPECT_EQ(db.stops[j].to_ns, d.stops[j].to_ns);
  }
}

// `poses_topic:` through the config: loadCapture reads the topic as the motion poses (not as the
// base trajectory), and the streamed stop detection of the run finds the same six stops.
TEST_P(BagPoses, ThePosesTopicKeyDrivesStopDetection) {
  const std::string yaml = "data: " + path() +
                           "\nposes_topic: /pose\nbase_lidar: top\nlidars:\n  top: {topic: /velodyne/points}\n"
                           "keyframes: {stop_detection: {enabled: true}}\n";
  const Config config = parseConfig(yaml, "poses.yaml", dir_);
  EXPECT_EQ(config.poses_topic, "/pose");
  const Capture whole = io::loadCapture(config);
  EXPECT_EQ(whole.motion_poses.size(), expected_.poses.size());
  EXPECT_TRUE(whole.base_poses.empty());
  const StopDetectionSettings& sd = config.keyframes.stop_detection;
  const StopDetection want = detectStops(whole, sd);
  EXPECT_EQ(want.motion, "poses");
  ASSERT_EQ(want.stops.size(), expected_.stops.size());
  for (std::size_t j = 0; j < want.stops.size(); ++j) {
    EXPECT_GE(want.stops[j].from_ns, expected_.stops[j].first) << j;
    EXPECT_LE(want.stops[j].to_ns, expected_.stops[j].second) << j;
  }
  const auto source = io::openScanSource(config);
  StopDetection got;
  const Capture streamed = streamStops(*source, sd, 1, &got);
  ASSERT_EQ(got.stops.size(), want.stops.size());
  for (std::size_t j = 0; j < want.stops.size(); ++j) {
    EXPECT_EQ(got.stops[j].from_ns, want.stops[j].from_ns) << j;
    EXPECT_EQ(got.stops[j].to_ns, want.stops[j].to_ns) << j;
  }
  EXPECT_EQ(streamed.lidars.at(0).scans.size(), want.stops.size());
}

INSTANTIATE_TEST_SUITE_P(Writers, BagPoses, ::testing::Values("poses_cdr.mcap", "poses_be.mcap", "poses.bag"),
                         [](const auto& info) {
                           std::string s = info.param;
                           for (char& ch : s)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return s;
                         });

TEST(BagPoseErrors, APosesTopicNeedsABag) {
  try {
    parseConfig("data: sweep\nposes_topic: /odom\nbase_lidar: top\nlidars:\n  top: {}\n", "c.yaml", "/tmp");
    FAIL() << "no error for poses_topic with a sweep directory";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kConfig);
    EXPECT_NE(std::string(e.what()).find("poses_topic: a pose topic is read from a ROS bag"), std::string::npos)
        << e.what();
  }
}

TEST(BagPoseErrors, ALidarTopicIsNotAPoseTopic) {
  const std::string dir = fixtureDir();
  ASSERT_FALSE(dir.empty());
  try {
    bag::readBagPoses({dir + "/poses_cdr.mcap"}, "/nope");
    FAIL() << "no error for a missing topic";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing topic '/nope'"), std::string::npos) << e.what();
  }
  bag::TopicInfo cloud{"/lidar/points", "sensor_msgs/msg/PointCloud2", "cdr", 3};
  try {
    bag::poseMessageType(cloud, "x.mcap");
    FAIL() << "no error for a PointCloud2 pose topic";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("unknown message type 'sensor_msgs/msg/PointCloud2' on the pose topic"),
              std::string::npos)
        << e.what();
  }
}

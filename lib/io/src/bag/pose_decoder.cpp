#include <algorithm>
#include <cmath>

#include "message_header.h"
#include "rigcal/core/error.h"
#include "rigcal/io/bag/pose_messages.h"

namespace rigcal::bag {

PoseMessageType poseMessageType(const TopicInfo& topic, const std::string& file) {
  const std::string& t = topic.type;
  if (t == "geometry_msgs/PoseStamped" || t == "geometry_msgs/msg/PoseStamped") return PoseMessageType::kPoseStamped;
  if (t == "nav_msgs/Odometry" || t == "nav_msgs/msg/Odometry") return PoseMessageType::kOdometry;
  throw Error(ErrorKind::kData, file,
              "unknown message type '" + t + "' on the pose topic '" + topic.name +
                  "' (rigcal reads geometry_msgs/PoseStamped and nav_msgs/Odometry)");
}

StampedPose decodePoseMessage(std::string_view data, PoseMessageType type, MessageEncoding encoding,
                              const ByteOrigin& origin) {
  const char* name = type == PoseMessageType::kPoseStamped ? "PoseStamped" : "Odometry";
  Cursor c = messageCursor(data, encoding, origin, name);
  StampedPose p;
  p.stamp_ns = readHeaderStamp(c, encoding);
  if (type == PoseMessageType::kOdometry) readString(c, encoding, "Odometry child_frame_id");
  Vec3 t;
  for (int i = 0; i < 3; ++i) t[i] = c.get<double>("Pose position");
  const std::size_t q_at = c.pos();
  double q[4];
  for (double& v : q) v = c.get<double>("Pose orientation");
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!std::isfinite(norm) || std::abs(norm - 1.0) > 1e-3 || !t.allFinite())
    c.failAt(q_at, std::string("not a pose: ") + name + " orientation has norm " + std::to_string(norm) +
                       " (a unit quaternion expected) or the position is not finite");
  const Eigen::Quaterniond quat(q[3] / norm, q[0] / norm, q[1] / norm, q[2] / norm);  // w, x, y, z
  p.T_W_B = makeSE3(quat.toRotationMatrix(), t);
  return p;
}

std::vector<StampedPose> readBagPoses(const std::vector<std::string>& bag_paths, const std::string& topic,
                                      const ReadLimits& limits) {
  const auto reader = openBags(bag_paths, limits);
  const std::size_t t = reader->topicIndex(topic);
  const TopicInfo& info = reader->topics()[t];
  const PoseMessageType type = poseMessageType(info, reader->path());
  const MessageEncoding encoding = reader->encodingOf(t);
  if (info.message_count == 0)
    throw Error(ErrorKind::kData, reader->path(), "empty topic '" + topic + "': the bag holds no message on it");
  reader->select({t});
  std::vector<StampedPose> poses;
  BagMessage m;
  while (reader->next(m)) poses.push_back(decodePoseMessage(m.data, type, encoding, m.origin));
  std::stable_sort(poses.begin(), poses.end(),
                   [](const StampedPose& a, const StampedPose& b) { return a.stamp_ns < b.stamp_ns; });
  for (std::size_t i = 1; i < poses.size(); ++i)
    if (poses[i].stamp_ns == poses[i - 1].stamp_ns)
      throw Error(ErrorKind::kData, reader->path() + " topic " + topic,
                  "two messages with header stamp " + std::to_string(poses[i].stamp_ns) + " ns");
  return poses;
}

}  // namespace rigcal::bag

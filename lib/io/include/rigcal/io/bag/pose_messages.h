// Pose messages of a bag -> StampedPose, for the motion of stop detection (`poses_topic:`,
// docs/input-formats.md "Stop detection"): geometry_msgs/PoseStamped and nav_msgs/Odometry, each
// in ROS 2 CDR or ROS 1 serialisation, as the ROS message definitions lay them out:
//   PoseStamped: std_msgs/Header header; Pose pose
//   Odometry:    std_msgs/Header header; string child_frame_id; PoseWithCovariance pose {Pose pose;
//                float64[36] covariance}; TwistWithCovariance twist (not read)
//   Pose: Point position {float64 x, y, z}; Quaternion orientation {float64 x, y, z, w}
// The stamp is header.stamp; the pose is the message's (its child frame in its header's frame).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "rigcal/core/pose_track.h"
#include "rigcal/io/bag/bag_reader.h"

namespace rigcal::bag {

enum class PoseMessageType { kPoseStamped, kOdometry };

/// The decoder for a topic's type; throws a kData Error naming `file` for any other type.
PoseMessageType poseMessageType(const TopicInfo& topic, const std::string& file);

/// Decodes one message; the orientation must be a unit quaternion within 1e-3 (it is then
/// normalised). Errors (kData) name the file and byte of `origin`.
StampedPose decodePoseMessage(std::string_view data, PoseMessageType type, MessageEncoding encoding,
                              const ByteOrigin& origin);

/// Every pose of `topic` in the bags (one pass over that topic only), in stamp order. Throws
/// (kData) for a missing or empty topic, another type or encoding, or two poses with one stamp.
std::vector<StampedPose> readBagPoses(const std::vector<std::string>& bag_paths, const std::string& topic,
                                      const ReadLimits& limits = {});

}  // namespace rigcal::bag

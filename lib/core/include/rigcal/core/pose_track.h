// Timed base poses: the one StampedPose (poses.txt, the simulator's truth) and PoseTrack, a base
// trajectory interpolated on SE(3) (DESIGN.md "Time"; nd-rigid-registration-cayley-covariance.md
// section III-C). Stamps in integer nanoseconds, poses T_W_B.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "rigcal/core/se3.h"

namespace rigcal {

struct StampedPose {
  std::int64_t stamp_ns = 0;        ///< [ns]
  SE3 T_W_B = SE3::Identity();      ///< base pose [m]
};

/// A base trajectory: poses T_W_B at increasing stamps, interpolated on SE(3) between them
/// (se3.h interpolate: T_a Exp(s Log(T_a^-1 T_b)), the geodesic).
class PoseTrack {
 public:
  PoseTrack() = default;
  /// Requires stamps strictly increasing and as many poses as stamps (else empty()).
  PoseTrack(std::vector<std::int64_t> stamps_ns, std::vector<SE3> T_W_B);

  bool empty() const { return stamps_.empty(); }
  std::size_t size() const { return stamps_.size(); }
  std::int64_t front() const { return stamps_.front(); }
  std::int64_t back() const { return stamps_.back(); }
  const std::vector<std::int64_t>& stamps() const { return stamps_; }
  const std::vector<SE3>& poses() const { return poses_; }

  /// T_W_B at t; outside [front, back] extrapolates the end segment up to max_extrapolation_ns,
  /// beyond that (or on an empty track) nullopt. A single-pose track is constant within the margin.
  std::optional<SE3> at(std::int64_t t_ns, std::int64_t max_extrapolation_ns = 0) const;

 private:
  std::vector<std::int64_t> stamps_;
  std::vector<SE3> poses_;
};

/// The track of stamped poses; empty when the stamps do not increase.
PoseTrack poseTrackOf(const std::vector<StampedPose>& poses);

}  // namespace rigcal

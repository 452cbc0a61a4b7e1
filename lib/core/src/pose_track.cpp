#include "rigcal/core/pose_track.h"

#include <algorithm>
#include <utility>

namespace rigcal {

PoseTrack poseTrackOf(const std::vector<StampedPose>& poses) {
  std::vector<std::int64_t> stamps;
  std::vector<SE3> T;
  for (const auto& p : poses) {
    stamps.push_back(p.stamp_ns);
    T.push_back(p.T_W_B);
  }
  return PoseTrack(std::move(stamps), std::move(T));
}

PoseTrack::PoseTrack(std::vector<std::int64_t> stamps_ns, std::vector<SE3> T_W_B) {
  if (stamps_ns.size() != T_W_B.size() || stamps_ns.empty()) return;
  for (std::size_t i = 1; i < stamps_ns.size(); ++i)
    if (stamps_ns[i] <= stamps_ns[i - 1]) return;
  stamps_ = std::move(stamps_ns);
  poses_ = std::move(T_W_B);
}

std::optional<SE3> PoseTrack::at(std::int64_t t, std::int64_t max_extrapolation_ns) const {
  if (stamps_.empty()) return std::nullopt;
  if (t < stamps_.front() - max_extrapolation_ns || t > stamps_.back() + max_extrapolation_ns) return std::nullopt;
  if (stamps_.size() == 1) return poses_.front();
  // Segment [i, i+1] containing t (the end segments for extrapolation).
  auto it = std::upper_bound(stamps_.begin(), stamps_.end(), t);
  std::size_t i = it == stamps_.begin() ? 0 : static_cast<std::size_t>(it - stamps_.begin()) - 1;
  i = std::min(i, stamps_.size() - 2);
  const double s = static_cast<double>(t - stamps_[i]) / static_cast<double>(stamps_[i + 1] - stamps_[i]);
  if (s == 0.0) return poses_[i];
  if (s == 1.0) return poses_[i + 1];
  return interpolate(poses_[i], poses_[i + 1], s);  // SE(3) geodesic (DESIGN.md "Time")
}

}  // namespace rigcal

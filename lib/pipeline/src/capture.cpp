#include "rigcal/pipeline/capture.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "rigcal/core/error.h"
#include "rigcal/pipeline/icp.h"
#include "rigcal/pipeline/initial_guess.h"
#include "rigcal/pipeline/keyframes.h"
#include "rigcal/pipeline/rig_odometry.h"
#include "rigcal/pipeline/stop_detection.h"

namespace rigcal {

namespace {

void throwIfCancelled(const CancelFn& cancelled, const std::string& where) {
  if (cancelled && cancelled()) throw Error(ErrorKind::kInterrupted, "interrupted " + where);
}

// Scan i of `scans` for the capture: moved out on its last use (uses[i] counts them down), copied before.
Scan takeScan(std::vector<Scan>& scans, std::size_t i, std::vector<int>* uses) {
  return --(*uses)[i] == 0 ? std::move(scans[i]) : scans[i];
}

// The initial base trajectory (rig_odometry.h): scan-to-map ICP over the base scans (shared with
// the per-lidar odometry of the automatic initial guess), or, where the base alone does not
// connect them, over the scans of all lidars merged through their initial extrinsics.
std::vector<SE3> icpTrajectory(const Capture& capture, const std::vector<std::vector<Scan>>& all,
                               const RigOdometrySettings& settings, const LogFn& log, KeyframedCapture* cap) {
  std::vector<std::optional<SE3>> T_B_L = {SE3::Identity()};
  for (std::size_t k = 1; k < capture.lidars.size(); ++k) T_B_L.push_back(capture.lidars[k].initial_extrinsic);
  const InitialTrajectory r = initialTrajectory(all, T_B_L, settings, log);
  if (!r.ok)
    throw Error(ErrorKind::kData, "initial base trajectory: " + r.message + "; provide poses.txt in the sweep directory");
  cap->trajectory_source = r.source;
  if (!r.message.empty()) cap->warnings.push_back("initial trajectory: " + r.message);
  return r.T_0_i;
}

Capture integrateDetectedStops(Capture capture, const CalibrateSettings& settings, const LogFn& log,
                               KeyframeSettings* keyframes) {
  const StopDetectionSettings& sd = settings.keyframes.stop_detection;
  StopDetection stops = detectStops(capture, sd, settings.num_threads);
  const std::size_t base_scans = capture.lidars[0].scans.size();
  capture = integrateStops(std::move(capture), &stops, sd);
  if (log) {
    std::string per_lidar;
    for (std::size_t k = 0; k < capture.lidars.size(); ++k) {
      int lo = 1 << 30, hi = 0;
      for (const auto& s : stops.stops) lo = std::min(lo, s.scans[k]), hi = std::max(hi, s.scans[k]);
      per_lidar += (k ? ", " : "") + capture.lidars[k].name + " " + std::to_string(lo) + "-" + std::to_string(hi);
    }
    log("stop detection (" + stops.motion + "): " + std::to_string(stops.stops.size()) + " stops in " +
        std::to_string(base_scans) + " base scans; scans integrated per stop: " + per_lidar);
  }
  for (std::size_t k = 0; k < capture.lidars.size(); ++k)
    if (capture.lidars[k].scans.empty())
      throw Error(ErrorKind::kData, capture.lidars[k].source,
                  "stop detection: no scan of lidar '" + capture.lidars[k].name + "' lies wholly inside a stop");
  keyframes->stop_and_go = false;  // every integrated stop is a keyframe
  keyframes->angle_deg = 0.0;
  keyframes->distance_m = 0.0;
  return capture;
}

}  // namespace

KeyframedCapture keyframeCapture(Capture capture, const CalibrateSettings& settings, const LogFn& log) {
  if (capture.lidars.empty()) throw Error(ErrorKind::kData, capture.source, "the capture has no lidars");
  // One continuous stop-and-go recording: one integrated scan per lidar and stop, and every stop a
  // keyframe (stop_detection.h).
  KeyframeSettings keyframe_settings = settings.keyframes;
  if (settings.keyframes.stop_detection.enabled && capture.mode != CaptureMode::kStatic)
    capture = integrateDetectedStops(std::move(capture), settings, log, &keyframe_settings);
  KeyframedCapture cap;
  cap.mode = capture.mode;
  cap.source = capture.source;
  std::vector<std::vector<Scan>> all(capture.lidars.size());
  for (std::size_t k = 0; k < capture.lidars.size(); ++k) {
    LidarRecording& rec = capture.lidars[k];
    if (rec.scans.empty()) throw Error(ErrorKind::kData, rec.source, "lidar '" + rec.name + "' has no scans");
    KeyframedLidar lc;
    lc.name = rec.name;
    lc.initial_extrinsic = rec.initial_extrinsic;
    lc.noise = rec.noise;
    lc.points = rec.points;
    lc.dropped = rec.dropped;
    lc.files = rec.files;
    all[k] = std::move(rec.scans);
    cap.lidars.push_back(std::move(lc));
  }

  // Base trajectory over all base scans.
  const std::vector<Scan>& base = all[0];
  std::vector<std::int64_t> base_stamps;
  for (const auto& s : base) base_stamps.push_back(s.stamp_ns);
  std::vector<SE3> base_poses;
  if (capture.mode == CaptureMode::kStatic) {
    base_poses.assign(base.size(), SE3::Identity());
    cap.trajectory_source = "static";
  } else if (!capture.base_poses.empty()) {
    const PoseTrack track = poseTrackOf(capture.base_poses);
    if (track.empty()) throw Error(ErrorKind::kData, capture.base_poses_source, "stamps are not increasing");
    for (const auto s : base_stamps) {
      const auto T = track.at(s, 50'000'000);
      if (!T) throw Error(ErrorKind::kData, capture.base_poses_source, "no pose near base scan stamp " + std::to_string(s));
      base_poses.push_back(*T);
    }
    const SE3 T0inv = base_poses.front().inverse();  // W = first base scan
    for (auto& T : base_poses) T = T0inv * T;
    cap.trajectory_source = "poses.txt";
  } else {
    cap.trajectory_source = "icp";
    base_poses = base.size() > 1 ? icpTrajectory(capture, all, settings.trajectory, log, &cap) : std::vector<SE3>{SE3::Identity()};
  }

  throwIfCancelled(settings.cancelled, "after the initial base trajectory");
  std::vector<Keyframe> keyframes;
  if (capture.mode == CaptureMode::kStatic) {
    keyframes.push_back(Keyframe{0, base_stamps.front(), SE3::Identity()});
  } else {
    keyframes = selectKeyframes(base_stamps, base_poses, keyframe_settings);
  }
  // Scans move into the capture on their last use (memory: a copy of every scan doubled the peak).
  std::vector<int> base_uses(base.size(), 0);
  for (const auto& kf : keyframes) ++base_uses[kf.base_scan];
  for (const auto& kf : keyframes) {
    cap.keyframe_stamps_ns.push_back(kf.stamp_ns);
    cap.T_W_B.push_back(kf.T_W_B);
    cap.lidars[0].scans.push_back(takeScan(all[0], kf.base_scan, &base_uses));
    cap.lidars[0].keyframe.push_back(static_cast<int>(cap.keyframe_stamps_ns.size()) - 1);
  }

  // Other lidars: each scan joins the keyframe nearest in time (within half the smallest
  // keyframe spacing, at most 0.5 s); one scan per (keyframe, lidar), the nearest.
  std::int64_t max_dt = 500'000'000;
  for (std::size_t i = 1; i < cap.keyframe_stamps_ns.size(); ++i)
    max_dt = std::min(max_dt, (cap.keyframe_stamps_ns[i] - cap.keyframe_stamps_ns[i - 1]) / 2);
  const PoseTrack track(base_stamps, base_poses);
  for (std::size_t k = 1; k < all.size(); ++k) {
    std::vector<std::int64_t> stamps;
    for (const auto& s : all[k]) stamps.push_back(s.stamp_ns);
    const AssignmentResult a = assignScans(keyframes, track, stamps, max_dt, max_dt);
    std::map<std::size_t, ScanAssignment> best;  // keyframe -> nearest scan
    for (const auto& s : a.assigned) {
      auto it = best.find(s.keyframe);
      if (it == best.end() || std::llabs(s.dt_ns) < std::llabs(it->second.dt_ns)) best[s.keyframe] = s;
    }
    std::vector<int> uses(all[k].size(), 0);
    for (const auto& [kf, s] : best) ++uses[s.scan];
    for (const auto& [kf, s] : best) {
      cap.lidars[k].scans.push_back(takeScan(all[k], s.scan, &uses));
      cap.lidars[k].keyframe.push_back(static_cast<int>(kf));
    }
    if (best.empty())
      throw Error(ErrorKind::kData, capture.lidars[k].source,
                  "no scan of lidar '" + cap.lidars[k].name + "' is within " + std::to_string(max_dt / 1'000'000) +
                      " ms of a base keyframe (are the stamps on the same clock?)");
    if (!a.unassigned.empty())
      cap.warnings.push_back(cap.lidars[k].name + ": " + std::to_string(a.unassigned.size()) +
                             " scans far from every keyframe were not used");
  }
  return cap;
}

}  // namespace rigcal

#include "rigcal/pipeline/capture.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "rigcal/core/error.h"
#include "rigcal/pipeline/deskew.h"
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

/// True when the scan carries per-point times that differ (it was taken while moving).
bool movingScan(const Scan& scan) {
  if (!scan.hasTime() || scan.time_s.size() != scan.size()) return false;
  const auto [lo, hi] = std::minmax_element(scan.time_s.begin(), scan.time_s.end());
  return *hi > *lo;
}

struct Deskewed {
  int scans = 0;
  std::size_t dropped = 0;
  double max_shift_m = 0.0;
};

/// A timed scan moved to the lidar pose at the keyframe stamp t_ref_ns (deskew.h; the points
/// and the offset between the scan's and the keyframe's stamps); others unchanged. Only where the
/// trajectory samples the motion densely, i.e. the base poses around the scan's stamp are at most
/// kMaxPoseGapInSpans scan spans apart (a continuous recording; a stop-and-go trajectory with one
/// pose per stop says nothing about the motion within a scan). Points at most one scan span plus
/// the stamp offset past the trajectory's ends are extrapolated.
constexpr double kMaxPoseGapInSpans = 2.0;
bool deskewable(const Scan& scan, const PoseTrack& track) {
  if (!movingScan(scan) || track.size() < 2) return false;
  const float span_s = *std::max_element(scan.time_s.begin(), scan.time_s.end());
  const auto& stamps = track.stamps();
  const auto after = std::upper_bound(stamps.begin(), stamps.end(), scan.stamp_ns);
  const auto hi = after == stamps.end() ? after - 1 : after;
  const auto lo = hi == stamps.begin() ? hi : hi - 1;
  return hi != lo && static_cast<double>(*hi - *lo) <= kMaxPoseGapInSpans * 1e9 * static_cast<double>(span_s);
}

/// Per-point times relative to t_ref_ns [s].
std::vector<float> timesFrom(const Scan& scan, std::int64_t t_ref_ns) {
  std::vector<float> out;
  const double offset_s = 1e-9 * static_cast<double>(scan.stamp_ns - t_ref_ns);
  for (const float t : scan.time_s) out.push_back(static_cast<float>(offset_s + t));
  return out;
}

Scan deskewTo(Scan scan, const PoseTrack& track, const SE3& T_B_L, std::int64_t t_ref_ns, Deskewed* d,
              std::vector<float>* times_from_ref = nullptr) {
  if (times_from_ref) times_from_ref->clear();
  if (!deskewable(scan, track)) return scan;
  const float span_s = *std::max_element(scan.time_s.begin(), scan.time_s.end());
  const std::int64_t margin =
      std::llabs(scan.stamp_ns - t_ref_ns) + std::llround(std::max(0.0f, span_s) * 1e9);
  DeskewResult r = deskew(scan, track, T_B_L, t_ref_ns, margin);
  if (times_from_ref && r.dropped == 0) *times_from_ref = timesFrom(scan, t_ref_ns);
  ++d->scans;
  d->dropped += r.dropped;
  d->max_shift_m = std::max(d->max_shift_m, r.max_shift_m);
  return std::move(r.scan);
}

// Every integrated stop is a keyframe: each lidar needs a scan in one.
void stopKeyframes(const Capture& capture, KeyframeSettings* keyframes) {
  for (std::size_t k = 0; k < capture.lidars.size(); ++k)
    if (capture.lidars[k].scans.empty())
      throw Error(ErrorKind::kData, capture.lidars[k].source,
                  "stop detection: no scan of lidar '" + capture.lidars[k].name + "' lies wholly inside a stop");
  keyframes->stop_and_go = false;  // every integrated stop is a keyframe
  keyframes->angle_deg = 0.0;
  keyframes->distance_m = 0.0;
}

Capture integrateDetectedStops(Capture capture, const CalibrateSettings& settings, const LogFn& log,
                               KeyframeSettings* keyframes) {
  const StopDetectionSettings& sd = settings.keyframes.stop_detection;
  StopDetection stops = detectStops(capture, sd, settings.num_threads);
  const std::size_t base_scans = capture.lidars[0].scans.size();
  capture = integrateStops(std::move(capture), &stops, sd);
  if (log) log(describeStops(stops, base_scans, capture));
  stopKeyframes(capture, keyframes);
  return capture;
}

}  // namespace

KeyframedCapture keyframeCapture(Capture capture, const CalibrateSettings& settings, const LogFn& log) {
  if (capture.lidars.empty()) throw Error(ErrorKind::kData, capture.source, "the capture has no lidars");
  // A configured point noise is a setting: out of range, it is refused before any work.
  for (const LidarRecording& rec : capture.lidars)
    if (std::string why; rec.noise && !rec.noise->isValid(&why))
      throw Error(ErrorKind::kUsage, "invalid settings: lidars." + rec.name + ".noise." + why);
  // One continuous stop-and-go recording: one integrated scan per lidar and stop, and every stop a
  // keyframe (stop_detection.h).
  KeyframeSettings keyframe_settings = settings.keyframes;
  if (capture.stops_integrated)
    stopKeyframes(capture, &keyframe_settings);
  else if (settings.keyframes.stop_detection.enabled && capture.mode != CaptureMode::kStatic)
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
    // Keyframe-only: the odometries register about one scan per keyframe spacing; stop-and-go
    // keyframes need the pose of every scan to find the stops.
    RigOdometrySettings trajectory = settings.trajectory;
    trajectory.odometry.stride_angle_deg = settings.keyframes.angle_deg;
    trajectory.odometry.stride_distance_m = settings.keyframes.distance_m;
    if (settings.keyframes.stop_and_go) trajectory.max_scan_stride = 1;
    base_poses = base.size() > 1 ? icpTrajectory(capture, all, trajectory, log, &cap) : std::vector<SE3>{SE3::Identity()};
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
  // The base poses at every base stamp place the other lidars' scans; static captures have no
  // motion to undo, so their deskew track is empty and leaves every scan as read.
  const PoseTrack base_track(base_stamps, base_poses);
  const PoseTrack track = capture.mode == CaptureMode::kStatic ? PoseTrack() : base_track;
  Deskewed deskewed;
  for (const auto& kf : keyframes) {
    cap.keyframe_stamps_ns.push_back(kf.stamp_ns);
    cap.T_W_B.push_back(kf.T_W_B);
    cap.lidars[0].scans.push_back(
        deskewTo(takeScan(all[0], kf.base_scan, &base_uses), track, SE3::Identity(), kf.stamp_ns, &deskewed));
    cap.lidars[0].keyframe.push_back(static_cast<int>(cap.keyframe_stamps_ns.size()) - 1);
  }

  // Other lidars: each scan joins the keyframe nearest in time (within half the smallest
  // keyframe spacing, at most 0.5 s); one scan per (keyframe, lidar), the nearest.
  std::int64_t max_dt = 500'000'000;
  for (std::size_t i = 1; i < cap.keyframe_stamps_ns.size(); ++i)
    max_dt = std::min(max_dt, (cap.keyframe_stamps_ns[i] - cap.keyframe_stamps_ns[i - 1]) / 2);
  for (std::size_t k = 1; k < all.size(); ++k) {
    std::vector<std::int64_t> stamps;
    for (const auto& s : all[k]) stamps.push_back(s.stamp_ns);
    const AssignmentResult a = assignScans(keyframes, base_track, stamps, max_dt, max_dt);
    std::map<std::size_t, ScanAssignment> best;  // keyframe -> nearest scan
    for (const auto& s : a.assigned) {
      auto it = best.find(s.keyframe);
      if (it == best.end() || std::llabs(s.dt_ns) < std::llabs(it->second.dt_ns)) best[s.keyframe] = s;
    }
    std::vector<int> uses(all[k].size(), 0);
    for (const auto& [kf, s] : best) ++uses[s.scan];
    const std::optional<SE3>& T_B_L = capture.lidars[k].initial_extrinsic;
    for (const auto& [kf, s] : best) {
      Scan scan = takeScan(all[k], s.scan, &uses);
      if (T_B_L) {
        cap.lidars[k].deskew_T_B_L = *T_B_L;
        cap.lidars[k].deskew_time_s.emplace_back();
        scan = deskewTo(std::move(scan), track, *T_B_L, keyframes[kf].stamp_ns, &deskewed,
                        &cap.lidars[k].deskew_time_s.back());
      } else {
        // `auto`: deskewed once its initial extrinsic is known (redeskew).
        cap.lidars[k].deskew_time_s.push_back(deskewable(scan, track) ? timesFrom(scan, keyframes[kf].stamp_ns)
                                                                       : std::vector<float>{});
      }
      cap.lidars[k].scans.push_back(std::move(scan));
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
  if (deskewed.scans > 0) {
    if (log)
      log("deskew: " + std::to_string(deskewed.scans) + " timed scans moved to their keyframe's pose (largest shift " +
          std::to_string(deskewed.max_shift_m).substr(0, 5) + " m" +
          (deskewed.dropped > 0 ? ", " + std::to_string(deskewed.dropped) + " points off the trajectory dropped" : "") + ")");
  }
  cap.deskew_track = track;
  return cap;
}

int redeskew(KeyframedCapture* cap, const std::vector<SE3>& T_B_L, double min_rotation_deg, double min_translation_m) {
  int redone = 0;
  for (std::size_t k = 1; k < cap->lidars.size() && k < T_B_L.size(); ++k) {
    KeyframedLidar& l = cap->lidars[k];
    // Not yet deskewed (`auto`): X_old absent, C_old the identity.
    const SE3 X_old = l.deskew_T_B_L.value_or(SE3::Identity());
    const bool first = !l.deskew_T_B_L;
    const SE3& X_new = T_B_L[k];
    if (l.deskew_time_s.size() != l.scans.size() ||
        (!first && rotationDistance(X_old, X_new) <= min_rotation_deg * M_PI / 180.0 &&
         translationDistance(X_old, X_new) <= min_translation_m))
      continue;
    bool any = false;
    for (std::size_t i = 0; i < l.scans.size(); ++i) {
      const std::vector<float>& times = l.deskew_time_s[i];
      Scan& scan = l.scans[i];
      if (times.size() != scan.size()) continue;
      const std::int64_t t_ref = cap->keyframe_stamps_ns[static_cast<std::size_t>(l.keyframe[i])];
      const std::optional<SE3> T_W_Bref = cap->deskew_track.at(t_ref, t_ref - cap->deskew_track.front());
      if (!T_W_Bref) continue;
      float last = std::nanf("");
      Eigen::Isometry3f M = Eigen::Isometry3f::Identity();
      for (std::size_t j = 0; j < times.size(); ++j) {
        if (!(times[j] == last)) {
          last = times[j];
          const std::int64_t tau = t_ref + std::llround(static_cast<double>(times[j]) * 1e9);
          const std::optional<SE3> T_W_B = cap->deskew_track.at(tau, std::llabs(tau - t_ref) + 1);
          const SE3 Delta = T_W_Bref->inverse() * T_W_B.value_or(*T_W_Bref);
          const SE3 C_new = X_new.inverse() * Delta * X_new;
          M = (first ? C_new : C_new * (X_old.inverse() * Delta * X_old).inverse()).cast<float>();
        }
        scan.points.col(static_cast<Eigen::Index>(j)) = M * scan.points.col(static_cast<Eigen::Index>(j));
      }
      any = true;
    }
    l.deskew_T_B_L = X_new;
    redone += any ? 1 : 0;
  }
  return redone;
}

}  // namespace rigcal

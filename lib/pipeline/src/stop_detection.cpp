#include "rigcal/pipeline/stop_detection.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "rigcal/core/error.h"
#include "rigcal/core/parallel.h"
#include "rigcal/core/pose_track.h"
#include "rigcal/pipeline/icp.h"

namespace rigcal {

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

// Scan-to-scan registration of consecutive base scans: point-to-plane from the identity with a
// gate wide enough for the step of a slowly moving rig (a faster one fails or lands far from the
// identity: moving either way).
IcpSettings stepIcpSettings() {
  IcpSettings s;
  s.method = IcpMethod::kPointToPlane;
  s.kernel = IcpRobustKernel::kHuber;
  s.max_correspondence_distance_m = 0.5;
  s.huber_delta_m = 0.1;
  s.max_iterations = 30;
  s.convergence_rotation_rad = 1e-5;  // 0.0006 deg, far below any still threshold
  s.convergence_translation_m = 1e-5;
  return s;
}

// The base scans voxel-downsampled for the step registration.
std::vector<Eigen::Matrix3Xf> downsampled(const std::vector<Scan>& base, const StopDetectionSettings& settings,
                                          int num_threads) {
  const int n = static_cast<int>(base.size());
  std::vector<Eigen::Matrix3Xf> down(base.size());
  parallelRanges(n, n, num_threads, [&](int, int b, int e) {
    for (int i = b; i < e; ++i) down[i] = voxelDownsample(base[i].points, settings.voxel_m);
  });
  return down;
}

void lidarSteps(const std::vector<Eigen::Matrix3Xf>& down, int num_threads, StopDetection* d) {
  const int n = static_cast<int>(down.size());
  const int steps = n - 1;
  std::vector<char> failed(static_cast<std::size_t>(std::max(steps, 0)), 0);
  const IcpSettings icp_settings = stepIcpSettings();
  parallelRanges(steps, steps, num_threads, [&](int, int b, int e) {
    for (int i = b; i < e; ++i) {
      // T_i_i+1: scan i+1 into the frame of scan i.
      const IcpTarget target(down[i], true, icp_settings.normal_neighbors);
      const IcpResult r = icp(down[i + 1], target, SE3::Identity(), icp_settings);
      // Out of iterations (correspondences flipping at the micrometre level) still gives the
      // step; a registration without correspondences or with singular equations gives none.
      if (r.status != IcpStatus::kConverged && r.status != IcpStatus::kMaxIterations) {
        failed[i] = 1;
        d->step_rotation_deg[i] = 180.0;
        d->step_translation_m[i] = 1e9;
        continue;
      }
      d->step_rotation_deg[i] = rotationDistance(r.T_target_source, SE3::Identity()) * kRadToDeg;
      d->step_translation_m[i] = r.T_target_source.translation().norm();
    }
  });
  d->failed_registrations = static_cast<std::size_t>(std::count(failed.begin(), failed.end(), 1));
}

void poseSteps(const Capture& capture, const std::vector<ScanExtent>& base, StopDetection* d) {
  const bool motion = !capture.motion_poses.empty();
  const std::vector<StampedPose>& poses = motion ? capture.motion_poses : capture.base_poses;
  const std::string& source = motion ? capture.motion_poses_source : capture.base_poses_source;
  const PoseTrack track = poseTrackOf(poses);
  if (track.empty()) throw Error(ErrorKind::kData, source, "stamps are not increasing");
  std::vector<SE3> T;
  for (const ScanExtent& s : base) {
    const std::optional<SE3> p = track.at(s.stamp_ns, 50'000'000);
    if (!p)
      throw Error(ErrorKind::kData, source,
                  "stop detection: no pose near base scan stamp " + std::to_string(s.stamp_ns));
    T.push_back(*p);
  }
  for (std::size_t i = 0; i + 1 < T.size(); ++i) {
    d->step_rotation_deg[i] = rotationDistance(T[i], T[i + 1]) * kRadToDeg;
    d->step_translation_m[i] = translationDistance(T[i], T[i + 1]);
  }
}

// How long scan s lasts [ns]: its last point time, else the typical spacing of its lidar's scans.
std::int64_t scanDuration(const ScanExtent& s, std::int64_t spacing_ns) {
  if (!s.timed) return spacing_ns;
  return std::max<std::int64_t>(0, static_cast<std::int64_t>(std::llround(double(s.last_time_s) * 1e9)));
}

std::int64_t medianSpacing(const std::vector<ScanExtent>& scans) {
  std::vector<std::int64_t> dt;
  for (std::size_t i = 1; i < scans.size(); ++i) dt.push_back(scans[i].stamp_ns - scans[i - 1].stamp_ns);
  if (dt.empty()) return 0;
  std::nth_element(dt.begin(), dt.begin() + dt.size() / 2, dt.end());
  return dt[dt.size() / 2];
}

// One scan from `parts` (in time order), in the lidar frame, without per-point time. Each part is
// released (moved from) as soon as it is merged.
Scan integrate(const std::vector<Scan*>& parts, std::int64_t stamp_ns) {
  Scan out;
  out.stamp_ns = stamp_ns;
  if (parts.size() == 1) {  // the default, max_scans 1: the scan itself, moved
    Scan& s = *parts.front();
    out.points = std::move(s.points);
    if (s.intensity.size() == static_cast<std::size_t>(out.points.cols())) out.intensity = std::move(s.intensity);
    if (s.label.size() == static_cast<std::size_t>(out.points.cols())) out.label = std::move(s.label);
    s = Scan();
    return out;
  }
  std::size_t n = 0;
  bool intensity = true, label = true;
  for (const Scan* s : parts) {
    n += s->size();
    intensity = intensity && s->intensity.size() == s->size();
    label = label && s->label.size() == s->size();
  }
  out.points.resize(3, static_cast<Eigen::Index>(n));
  Eigen::Index at = 0;
  for (Scan* s : parts) {
    out.points.middleCols(at, s->points.cols()) = s->points;
    at += s->points.cols();
    if (intensity) out.intensity.insert(out.intensity.end(), s->intensity.begin(), s->intensity.end());
    if (label) out.label.insert(out.label.end(), s->label.begin(), s->label.end());
    *s = Scan();  // release the raw scan as soon as it is merged
  }
  return out;
}

}  // namespace

std::vector<std::pair<std::size_t, std::size_t>> stopRuns(const std::vector<bool>& still_step, std::size_t n_scans,
                                                          int min_scans) {
  std::vector<std::pair<std::size_t, std::size_t>> runs;
  auto still = [&](std::size_t step) { return step >= still_step.size() || still_step[step]; };
  std::size_t i = 0;
  while (i < n_scans) {
    // Scan i is in a stop when the step before it (i - 1) and after it (i) are still.
    const auto in_stop = [&](std::size_t j) { return (j == 0 || still(j - 1)) && still(j); };
    if (!in_stop(i)) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j + 1 < n_scans && in_stop(j + 1)) ++j;
    if (j - i + 1 >= static_cast<std::size_t>(std::max(min_scans, 1))) runs.push_back({i, j});
    i = j + 1;
  }
  return runs;
}

ScanExtent scanExtent(const Scan& scan) {
  ScanExtent e;
  e.stamp_ns = scan.stamp_ns;
  e.points = scan.size();
  e.timed = scan.hasTime();
  if (e.timed) e.last_time_s = *std::max_element(scan.time_s.begin(), scan.time_s.end());
  return e;
}

StopDetection detectStops(const Capture& capture, const std::vector<ScanExtent>& base,
                          const std::vector<Eigen::Matrix3Xf>& downsampled_base, const StopDetectionSettings& settings,
                          int num_threads) {
  if (capture.lidars.empty() || base.empty())
    throw Error(ErrorKind::kData, capture.source, "stop detection: the base lidar has no scans");
  StopDetection d;
  const std::size_t steps = base.size() - 1;
  d.step_rotation_deg.assign(steps, 0.0);
  d.step_translation_m.assign(steps, 0.0);
  if (settings.motion == StopMotionSource::kPoses && capture.base_poses.empty() && capture.motion_poses.empty())
    throw Error(ErrorKind::kData, capture.source,
                "stop detection: keyframes.stop_detection.motion is poses but the capture has no base poses");
  if (stopMotionFromPoses(capture, settings)) {
    d.motion = "poses";
    poseSteps(capture, base, &d);
  } else {
    if (downsampled_base.size() != base.size())
      throw std::logic_error("stop detection: a downsampled base scan per base scan expected");
    d.motion = "lidar";
    lidarSteps(downsampled_base, num_threads, &d);
  }
  std::vector<bool> still(steps);
  for (std::size_t i = 0; i < steps; ++i)
    still[i] = d.step_rotation_deg[i] < settings.still_angle_deg && d.step_translation_m[i] < settings.still_distance_m;

  const std::int64_t spacing = medianSpacing(base);
  for (const auto& [first, last] : stopRuns(still, base.size(), settings.min_scans)) {
    DetectedStop s;
    s.first_scan = first;
    s.last_scan = last;
    s.from_ns = base[first].stamp_ns;
    s.to_ns = last + 1 < base.size() ? base[last + 1].stamp_ns : base[last].stamp_ns + scanDuration(base[last], spacing);
    s.stamp_ns = base[first + (last - first) / 2].stamp_ns;
    d.stops.push_back(s);
  }
  if (d.stops.empty()) {
    std::ostringstream os;
    os << "stop detection (" << d.motion << ") found no stop of " << settings.min_scans
       << " or more still base scans in " << base.size() << " scans";
    if (steps > 0) {
      os << "; the smallest step between consecutive base scans is "
         << *std::min_element(d.step_rotation_deg.begin(), d.step_rotation_deg.end()) << " deg / "
         << *std::min_element(d.step_translation_m.begin(), d.step_translation_m.end())
         << " m, keyframes.stop_detection.still_angle_deg / still_distance_m are " << settings.still_angle_deg << " / "
         << settings.still_distance_m;
    }
    if (d.failed_registrations > 0) os << "; " << d.failed_registrations << " registrations failed";
    throw Error(ErrorKind::kData, capture.lidars[0].source, os.str());
  }
  return d;
}

bool stopMotionFromPoses(const Capture& capture, const StopDetectionSettings& settings) {
  return settings.motion == StopMotionSource::kPoses ||
         (settings.motion == StopMotionSource::kAuto && (!capture.base_poses.empty() || !capture.motion_poses.empty()));
}

StopDetection detectStops(const Capture& capture, const StopDetectionSettings& settings, int num_threads) {
  if (capture.lidars.empty() || capture.lidars[0].scans.empty())
    throw Error(ErrorKind::kData, capture.source, "stop detection: the base lidar has no scans");
  const std::vector<Scan>& base = capture.lidars[0].scans;
  std::vector<ScanExtent> extents;
  for (const Scan& s : base) extents.push_back(scanExtent(s));
  std::vector<Eigen::Matrix3Xf> down;
  if (!stopMotionFromPoses(capture, settings)) down = downsampled(base, settings, num_threads);
  return detectStops(capture, extents, down, settings, num_threads);
}

std::vector<std::size_t> stopMembers(const std::vector<ScanExtent>& scans, const DetectedStop& stop,
                                     const StopDetectionSettings& settings) {
  const std::int64_t spacing = medianSpacing(scans);
  std::vector<std::size_t> inside;
  for (std::size_t i = 0; i < scans.size(); ++i) {
    const ScanExtent& s = scans[i];
    if (s.points > 0 && s.stamp_ns >= stop.from_ns && s.stamp_ns + scanDuration(s, spacing) <= stop.to_ns)
      inside.push_back(i);
  }
  if (settings.max_scans > 0 && inside.size() > static_cast<std::size_t>(settings.max_scans)) {
    const std::size_t skip = (inside.size() - static_cast<std::size_t>(settings.max_scans)) / 2;
    inside = std::vector<std::size_t>(inside.begin() + static_cast<std::ptrdiff_t>(skip),
                                      inside.begin() + static_cast<std::ptrdiff_t>(skip) + settings.max_scans);
  }
  return inside;
}

Capture integrateStops(Capture capture, StopDetection* detection, const StopDetectionSettings& settings) {
  for (DetectedStop& stop : detection->stops) stop.scans.assign(capture.lidars.size(), 0);
  for (std::size_t k = 0; k < capture.lidars.size(); ++k) {
    std::vector<Scan>& scans = capture.lidars[k].scans;
    std::vector<ScanExtent> extents;
    for (const Scan& s : scans) extents.push_back(scanExtent(s));
    std::vector<Scan> integrated;
    for (DetectedStop& stop : detection->stops) {
      std::vector<Scan*> inside;
      for (const std::size_t i : stopMembers(extents, stop, settings)) inside.push_back(&scans[i]);
      stop.scans[k] = static_cast<int>(inside.size());
      if (!inside.empty()) integrated.push_back(integrate(inside, stop.stamp_ns));
    }
    scans = std::move(integrated);
  }
  return capture;
}

std::string describeStops(const StopDetection& detection, std::size_t base_scans, const Capture& capture) {
  std::string per_lidar;
  for (std::size_t k = 0; k < capture.lidars.size(); ++k) {
    int lo = 1 << 30, hi = 0;
    for (const auto& s : detection.stops) lo = std::min(lo, s.scans.at(k)), hi = std::max(hi, s.scans.at(k));
    per_lidar += (k ? ", " : "") + capture.lidars[k].name + " " + std::to_string(lo) + "-" + std::to_string(hi);
  }
  return "stop detection (" + detection.motion + "): " + std::to_string(detection.stops.size()) + " stops in " +
         std::to_string(base_scans) + " base scans; scans integrated per stop: " + per_lidar;
}

Capture streamStops(ScanSource& source, const StopDetectionSettings& settings, int num_threads,
                    StopDetection* detection, const LogFn& log) {
  Capture capture = source.skeleton();
  const std::size_t n = capture.lidars.size();
  if (n == 0) throw Error(ErrorKind::kData, capture.source, "the capture has no lidars");
  const bool from_poses = stopMotionFromPoses(capture, settings);

  // Pass 1: every lidar's extents (stamp, duration, size); the base scans downsampled for the
  // step registration. No full scan is kept.
  std::vector<std::vector<ScanExtent>> extents(n);
  std::vector<Eigen::Matrix3Xf> down;
  const std::vector<ScanCounts> counts =
      source.forEachScan(std::vector<bool>(n, true), [&](std::size_t k, Scan&& scan) {
        extents.at(k).push_back(scanExtent(scan));
        if (k == 0 && !from_poses) down.push_back(voxelDownsample(scan.points, settings.voxel_m));
      });
  for (std::size_t k = 0; k < n; ++k) {
    LidarRecording& rec = capture.lidars[k];
    rec.points = counts[k].points;
    rec.dropped = counts[k].dropped;
    rec.files = counts[k].scans;
    if (log) log("read " + rec.name + ": " + std::to_string(rec.files) + " scans, " + std::to_string(rec.points) + " points");
    // In stamp order, as the whole capture holds them (ties keep the source's order).
    std::vector<std::size_t> order(extents[k].size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return extents[k][a].stamp_ns < extents[k][b].stamp_ns; });
    std::vector<ScanExtent> sorted;
    for (const std::size_t i : order) sorted.push_back(extents[k][i]);
    extents[k] = std::move(sorted);
    if (k == 0 && !from_poses) {
      std::vector<Eigen::Matrix3Xf> d(order.size());
      for (std::size_t i = 0; i < order.size(); ++i) d[i] = std::move(down.at(order[i]));
      down = std::move(d);
    }
  }
  *detection = detectStops(capture, extents[0], down, settings, num_threads);
  down = {};

  // Which scans each stop integrates, by stamp (unique per lidar: the source checks it).
  struct Slot {
    std::size_t stop = 0, part = 0;
  };
  std::vector<std::vector<std::pair<std::int64_t, Slot>>> keep(n);
  std::vector<std::vector<std::vector<Scan>>> parts(n);  // [lidar][stop][part]
  std::vector<std::vector<std::size_t>> missing(n);     // [lidar][stop]: parts not yet read
  std::vector<bool> wanted(n, false);
  for (DetectedStop& stop : detection->stops) stop.scans.assign(n, 0);
  for (std::size_t k = 0; k < n; ++k) {
    parts[k].resize(detection->stops.size());
    missing[k].assign(detection->stops.size(), 0);
    for (std::size_t j = 0; j < detection->stops.size(); ++j) {
      const std::vector<std::size_t> members = stopMembers(extents[k], detection->stops[j], settings);
      detection->stops[j].scans[k] = static_cast<int>(members.size());
      parts[k][j].resize(members.size());
      missing[k][j] = members.size();
      for (std::size_t p = 0; p < members.size(); ++p) keep[k].push_back({extents[k][members[p]].stamp_ns, Slot{j, p}});
      wanted[k] = wanted[k] || !members.empty();
    }
    std::sort(keep[k].begin(), keep[k].end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
  }
  extents = {};

  // Pass 2: only the chosen scans are kept; a stop is integrated as soon as its last part is read.
  std::vector<std::vector<Scan>> integrated(n, std::vector<Scan>(detection->stops.size()));
  source.forEachScan(wanted, [&](std::size_t k, Scan&& scan) {
    const auto it = std::lower_bound(keep[k].begin(), keep[k].end(), scan.stamp_ns,
                                     [](const auto& e, std::int64_t t) { return e.first < t; });
    if (it == keep[k].end() || it->first != scan.stamp_ns) return;
    const Slot slot = it->second;
    parts[k][slot.stop][slot.part] = std::move(scan);
    if (--missing[k][slot.stop] > 0) return;
    std::vector<Scan*> ptrs;
    for (Scan& s : parts[k][slot.stop]) ptrs.push_back(&s);
    integrated[k][slot.stop] = integrate(ptrs, detection->stops[slot.stop].stamp_ns);
    parts[k][slot.stop] = {};
  });
  for (std::size_t k = 0; k < n; ++k) {
    for (std::size_t j = 0; j < detection->stops.size(); ++j) {
      if (missing[k][j] > 0)
        throw Error(ErrorKind::kData, capture.lidars[k].source,
                    "stop detection: the second pass over the recording did not return the scans of the first");
      if (detection->stops[j].scans[k] > 0) capture.lidars[k].scans.push_back(std::move(integrated[k][j]));
    }
  }
  if (log) log(describeStops(*detection, static_cast<std::size_t>(counts[0].scans), capture));
  capture.stops_integrated = true;
  return capture;
}

}  // namespace rigcal

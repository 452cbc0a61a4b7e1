#include "rigcal/pipeline/stop_detection.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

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

void lidarSteps(const std::vector<Scan>& base, const StopDetectionSettings& settings, int num_threads,
                StopDetection* d) {
  const int n = static_cast<int>(base.size());
  std::vector<Eigen::Matrix3Xf> down(base.size());
  parallelRanges(n, n, num_threads, [&](int, int b, int e) {
    for (int i = b; i < e; ++i) down[i] = voxelDownsample(base[i].points, settings.voxel_m);
  });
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

void poseSteps(const Capture& capture, StopDetection* d) {
  const PoseTrack track = poseTrackOf(capture.base_poses);
  if (track.empty()) throw Error(ErrorKind::kData, capture.base_poses_source, "stamps are not increasing");
  std::vector<SE3> T;
  for (const Scan& s : capture.lidars[0].scans) {
    const std::optional<SE3> p = track.at(s.stamp_ns, 50'000'000);
    if (!p)
      throw Error(ErrorKind::kData, capture.base_poses_source,
                  "stop detection: no pose near base scan stamp " + std::to_string(s.stamp_ns));
    T.push_back(*p);
  }
  for (std::size_t i = 0; i + 1 < T.size(); ++i) {
    d->step_rotation_deg[i] = rotationDistance(T[i], T[i + 1]) * kRadToDeg;
    d->step_translation_m[i] = translationDistance(T[i], T[i + 1]);
  }
}

// How long scan s lasts [ns]: its last point time, else the typical spacing of its lidar's scans.
std::int64_t scanDuration(const Scan& s, std::int64_t spacing_ns) {
  if (!s.hasTime()) return spacing_ns;
  const float t = *std::max_element(s.time_s.begin(), s.time_s.end());
  return std::max<std::int64_t>(0, static_cast<std::int64_t>(std::llround(double(t) * 1e9)));
}

std::int64_t medianSpacing(const std::vector<Scan>& scans) {
  std::vector<std::int64_t> dt;
  for (std::size_t i = 1; i < scans.size(); ++i) dt.push_back(scans[i].stamp_ns - scans[i - 1].stamp_ns);
  if (dt.empty()) return 0;
  std::nth_element(dt.begin(), dt.begin() + dt.size() / 2, dt.end());
  return dt[dt.size() / 2];
}

// One scan from `parts` (in time order), in the lidar frame, without per-point time.
Scan integrate(std::vector<Scan*> parts, std::int64_t stamp_ns) {
  Scan out;
  out.stamp_ns = stamp_ns;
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

StopDetection detectStops(const Capture& capture, const StopDetectionSettings& settings, int num_threads) {
  if (capture.lidars.empty() || capture.lidars[0].scans.empty())
    throw Error(ErrorKind::kData, capture.source, "stop detection: the base lidar has no scans");
  const std::vector<Scan>& base = capture.lidars[0].scans;
  StopDetection d;
  const std::size_t steps = base.size() - 1;
  d.step_rotation_deg.assign(steps, 0.0);
  d.step_translation_m.assign(steps, 0.0);
  const bool poses = settings.motion == StopMotionSource::kPoses ||
                     (settings.motion == StopMotionSource::kAuto && !capture.base_poses.empty());
  if (settings.motion == StopMotionSource::kPoses && capture.base_poses.empty())
    throw Error(ErrorKind::kData, capture.source,
                "stop detection: keyframes.stop_detection.motion is poses but the capture has no base poses");
  if (poses) {
    d.motion = "poses";
    poseSteps(capture, &d);
  } else {
    d.motion = "lidar";
    lidarSteps(base, settings, num_threads, &d);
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

Capture integrateStops(Capture capture, StopDetection* detection, const StopDetectionSettings& settings) {
  for (DetectedStop& stop : detection->stops) stop.scans.assign(capture.lidars.size(), 0);
  for (std::size_t k = 0; k < capture.lidars.size(); ++k) {
    std::vector<Scan>& scans = capture.lidars[k].scans;
    const std::int64_t spacing = medianSpacing(scans);
    std::vector<Scan> integrated;
    for (DetectedStop& stop : detection->stops) {
      std::vector<Scan*> inside;
      for (Scan& s : scans)
        if (s.size() > 0 && s.stamp_ns >= stop.from_ns && s.stamp_ns + scanDuration(s, spacing) <= stop.to_ns)
          inside.push_back(&s);
      if (settings.max_scans > 0 && inside.size() > static_cast<std::size_t>(settings.max_scans)) {
        const std::size_t skip = (inside.size() - static_cast<std::size_t>(settings.max_scans)) / 2;
        inside = std::vector<Scan*>(inside.begin() + static_cast<std::ptrdiff_t>(skip),
                                    inside.begin() + static_cast<std::ptrdiff_t>(skip) + settings.max_scans);
      }
      stop.scans[k] = static_cast<int>(inside.size());
      if (!inside.empty()) integrated.push_back(integrate(inside, stop.stamp_ns));
    }
    scans = std::move(integrated);
  }
  return capture;
}

}  // namespace rigcal

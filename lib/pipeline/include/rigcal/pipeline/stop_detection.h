// Stop detection: one continuous recording of a stop-and-go rotation (the lidars keep scanning
// while the rig moves from one stop to the next) becomes one static scan per lidar and stop, as if
// the capture had been recorded stop by stop. In memory only (Capture in, Capture out).
//
// Motion between consecutive base scans i and i+1 is measured from the given base poses
// (T_W_B(t_i)^-1 T_W_B(t_i+1), interpolated on SE(3)) or from the base lidar itself: scan i+1
// registered to scan i (both voxel-downsampled, point-to-plane ICP from the identity). A step is
// still when its rotation and translation are below the thresholds. A base scan is in a stop when
// the steps to both neighbours are still (so a scan during which the rig starts or stops moving is
// never in one); a stop is a run of at least min_scans such scans. Its still window runs from the
// first scan's stamp to the stamp of the scan after the last (the end of the last scan when it is
// the recording's last), and every lidar's scans that lie wholly in the window are integrated:
// their points concatenated in the lidar frame, stamped with the stop's middle base scan, without
// per-point time (the rig is still: nothing to deskew).
#pragma once

#include <cstddef>
#include <cstdint>
#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "rigcal/core/calibrate_settings.h"
#include "rigcal/core/capture.h"
#include "rigcal/core/scan.h"
#include "rigcal/core/scan_source.h"

namespace rigcal {

struct DetectedStop {
  std::size_t first_scan = 0;    ///< first base scan of the stop (index into the base scans)
  std::size_t last_scan = 0;     ///< last base scan of the stop
  std::int64_t from_ns = 0;      ///< still window start: stamp of first_scan [ns]
  std::int64_t to_ns = 0;        ///< still window end [ns]
  std::int64_t stamp_ns = 0;     ///< keyframe stamp: the middle base scan of the stop [ns]
  std::vector<int> scans;        ///< scans integrated per lidar (capture order)
};

struct StopDetection {
  std::vector<DetectedStop> stops;
  std::string motion;                    ///< "poses" or "lidar": what the motion was measured from
  std::vector<double> step_rotation_deg; ///< base motion from scan i to scan i+1 [deg] (n-1 values)
  std::vector<double> step_translation_m;///< ... [m]
  std::size_t failed_registrations = 0;  ///< lidar steps whose ICP failed (too few correspondences, singular): moving
};

/// Runs of base scans that are stops: scan i is in a stop when step i-1 (to scan i-1) and step i
/// (to scan i+1) are both still (a step that does not exist, at the ends, counts as still); runs
/// shorter than min_scans are dropped. `still_step` has one entry per step (n_scans - 1). Returns
/// [first, last] per run, in order.
std::vector<std::pair<std::size_t, std::size_t>> stopRuns(const std::vector<bool>& still_step, std::size_t n_scans,
                                                          int min_scans);

/// What stop detection needs of a scan besides the base scans' downsampled points.
struct ScanExtent {
  std::int64_t stamp_ns = 0;
  std::size_t points = 0;   ///< points in the scan
  bool timed = false;       ///< has per-point times
  float last_time_s = 0.f;  ///< its largest per-point time (timed) [s]
};
ScanExtent scanExtent(const Scan& scan);

/// True when the motion comes from poses (motion poses, or auto with poses): the capture's
/// motion_poses when it has them (a pose topic), else its base poses.
bool stopMotionFromPoses(const Capture& capture, const StopDetectionSettings& settings);

/// Measures the base motion and finds the stops of `capture` (base lidar = lidars[0]). Throws
/// rigcal::Error (kData) when motion = poses and a base scan has no pose, or when there is no stop.
StopDetection detectStops(const Capture& capture, const StopDetectionSettings& settings, int num_threads = 1);
/// The same from the base scans' extents in stamp order and, unless the motion comes from the
/// poses, each base scan voxel-downsampled by settings.voxel_m (icp.h voxelDownsample), in the same
/// order; `capture` gives the poses and the names for messages (its scans are not read).
StopDetection detectStops(const Capture& capture, const std::vector<ScanExtent>& base,
                          const std::vector<Eigen::Matrix3Xf>& downsampled_base, const StopDetectionSettings& settings,
                          int num_threads = 1);

/// The scans (indices into `scans`, one lidar's extents in stamp order) that `stop` integrates:
/// those with points lying wholly in its still window, at most max_scans (> 0) of them from the
/// middle.
std::vector<std::size_t> stopMembers(const std::vector<ScanExtent>& scans, const DetectedStop& stop,
                                     const StopDetectionSettings& settings);

/// The capture with every lidar's scans replaced by one integrated scan per detected stop (a lidar
/// with no scan wholly inside a stop has none there). Base poses and everything else are kept.
Capture integrateStops(Capture capture, StopDetection* detection, const StopDetectionSettings& settings);

/// detectStops + integrateStops over a recording read scan by scan, in bounded memory, with the
/// same result bit for bit (capture.stops_integrated is set, for keyframeCapture). Two passes
/// over the source: the first keeps each lidar's scan extents and the base scans downsampled (or
/// nothing of them, motion from poses), and finds the stops; the second keeps only the scans the
/// stops integrate, integrating each stop as soon as its last scan is read. Peak: the downsampled
/// base scans, then the integrated scans plus one stop's parts, plus what the source holds (one
/// decoded scan, a bag's current chunk). Logs the counts read and describeStops().
Capture streamStops(ScanSource& source, const StopDetectionSettings& settings, int num_threads,
                    StopDetection* detection, const LogFn& log = {});

/// The log line of a detection: stops, base scans, scans integrated per stop and lidar.
std::string describeStops(const StopDetection& detection, std::size_t base_scans, const Capture& capture);

}  // namespace rigcal

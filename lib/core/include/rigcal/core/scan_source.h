// A recording read scan by scan, for the passes that must not hold the whole recording in memory
// (stop detection over a continuous stop-and-go recording, pipeline/stop_detection.h). io
// implements it over a sweep directory or ROS bags (io/load_capture.h openScanSource); the
// pipeline only sees scans handed to a sink, never a file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "rigcal/core/capture.h"
#include "rigcal/core/scan.h"

namespace rigcal {

/// What a pass read of one lidar (as LidarRecording counts them).
struct ScanCounts {
  std::int64_t points = 0;   ///< valid points kept by the reader's filter
  std::int64_t dropped = 0;  ///< dropped by it (NaN/Inf/zero/out of range)
  int scans = 0;             ///< scans (files, messages) read
};

class ScanSource {
 public:
  /// sink(lidar, scan): lidar indexes skeleton().lidars; the scan is the sink's to keep or drop.
  using Sink = std::function<void(std::size_t lidar, Scan&& scan)>;
  virtual ~ScanSource() = default;
  /// The capture without scans: every lidar's name, source, initial extrinsic and noise (base
  /// lidar first), the mode, the base poses.
  virtual const Capture& skeleton() const = 0;
  /// Reads the recording once, front to back, handing each scan of the lidars with wanted[k] to
  /// the sink as soon as it is decoded and filtered, exactly as the whole-capture reader keeps it.
  /// The order of scans is the source's (a bag: log time; a sweep directory: lidar by lidar, each
  /// in stamp order), not necessarily stamp order. Holds at most one decoded scan (plus the bag's
  /// current chunk) itself. Returns each wanted lidar's counts (zero for the others).
  virtual std::vector<ScanCounts> forEachScan(const std::vector<bool>& wanted, const Sink& sink) = 0;
};

}  // namespace rigcal

// A config's recording into the in-memory Capture (core/capture.h): every lidar's scans from the
// sweep directory (base lidar first, then config order), each lidar's initial extrinsic and noise
// from the config, and the sweep directory's poses.txt if present.
#pragma once

#include <memory>

#include "rigcal/core/calibrate_settings.h"
#include "rigcal/core/calibration_result.h"
#include "rigcal/core/capture.h"
#include "rigcal/core/scan_source.h"
#include "rigcal/io/config.h"

namespace rigcal::io {

/// Reads the capture. Throws rigcal::Error (kData) naming the folder or file, and kInterrupted
/// when `cancelled` returns true (polled between scan files).
Capture loadCapture(const Config& config, const LogFn& log = {}, const CancelFn& cancelled = {});

/// The config's recording as a ScanSource (core/scan_source.h): the skeleton (lidars, mode, base
/// poses) is read at once, the scans only by forEachScan, one at a time, each decoded and filtered
/// exactly as loadCapture keeps it (loadCapture is one forEachScan over every lidar, then each
/// lidar's scans sorted by stamp). A bag pass rewinds the bags and reads only the wanted lidars'
/// topics; it throws (kData) at its end when a lidar has two messages with one header stamp.
/// The source refers to `config`, which must outlive it.
std::unique_ptr<ScanSource> openScanSource(const Config& config, const CancelFn& cancelled = {});

/// The calibrate settings the config's sections give (struct defaults where a key is absent);
/// num_threads from the config's `threads` (0: all hardware threads).
CalibrateSettings calibrateSettings(const Config& config);

/// Records where the run's inputs came from in result->config_echo (`config`, `data`: absolute
/// paths), for the results files and `rigcal report`.
void echoConfig(const Config& config, CalibrationResult* result);

}  // namespace rigcal::io

// The capture a run calibrates, read from the config: the whole recording (io::loadCapture), or,
// for a continuous stop-and-go recording with keyframes.stop_detection, only the scans its stops
// integrate, streamed in bounded memory (io::openScanSource -> pipeline streamStops).
#pragma once

#include "rigcal/core/calibrate_settings.h"
#include "rigcal/core/capture.h"
#include "rigcal/io/config.h"

namespace rigcal::app {

Capture readCapture(const Config& config, const CalibrateSettings& settings, const LogFn& log = {});

}  // namespace rigcal::app

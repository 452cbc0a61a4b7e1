#include "read_capture.h"

#include "rigcal/io/load_capture.h"
#include "rigcal/pipeline/stop_detection.h"

namespace rigcal::app {

Capture readCapture(const Config& config, const CalibrateSettings& settings, const LogFn& log) {
  const StopDetectionSettings& sd = settings.keyframes.stop_detection;
  if (!sd.enabled || config.capture.mode == CaptureMode::kStatic) return io::loadCapture(config, log, settings.cancelled);
  const std::unique_ptr<ScanSource> source = io::openScanSource(config, settings.cancelled);
  StopDetection detection;
  return streamStops(*source, sd, settings.num_threads, &detection, log);
}

}  // namespace rigcal::app

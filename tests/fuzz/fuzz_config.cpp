// libFuzzer target: the calibration config loader (yaml-cpp parse, key binding, validation) on
// arbitrary text. A rigcal::Error is the expected outcome for a bad config; anything else (a crash,
// a sanitizer report, another exception escaping) is a finding. docs/reliability.md "Fuzzing".
#include <cstddef>
#include <cstdint>
#include <string>

#include "rigcal/io/config.h"
#include "rigcal/core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const rigcal::Config config = rigcal::parseConfig(text, "fuzz.yaml", "/nonexistent-fuzz-base");
    (void)rigcal::dumpConfig(config);
  } catch (const rigcal::Error&) {
  }
  return 0;
}

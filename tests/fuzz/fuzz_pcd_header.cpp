// libFuzzer target: the PCD reader (header validation, ascii body, binary / binary_compressed
// bodies through PCL) and the filtering into a Scan, on arbitrary bytes named "fuzz.pcd".
// A rigcal::Error is the expected outcome for malformed input; anything else (a crash, a sanitizer
// report, another exception escaping) is a finding. docs/reliability.md "Fuzzing".
#include <cstddef>
#include <cstdint>
#include <string>

#include "rigcal/core/error.h"
#include "rigcal/io/point_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  const rigcal::ReadOptions options;  // the defaults calibrate uses before the config narrows them
  try {
    rigcal::readPointBytes(bytes, "fuzz.pcd", options);
  } catch (const rigcal::Error&) {
  }
  return 0;
}

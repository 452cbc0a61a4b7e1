// Writing a simulated scan as the PCD file of a sweep directory (DESIGN.md "Sweep directory").
#pragma once

#include <string>

#include "rigcal/core/scan.h"

namespace rigcal::io {

/// Writes `scan` as PCD v0.7 `DATA binary` with the fields x y z intensity t plane_id
/// (float32 x5, int32; t = per-point time relative to the scan stamp [s], 0 when the scan has no
/// times; intensity 0 and plane_id -1 when absent). The bytes depend on the scan only, so equal
/// scans give equal files. Readable by pcl::io::loadPCDFile. Returns false (with *error set)
/// when the file cannot be written.
bool writeSweepPcd(const std::string& path, const Scan& scan, std::string* error);

}  // namespace rigcal::io

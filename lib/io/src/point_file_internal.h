// Internal to lib/io: the format readers fill a RawCloud (every point of the file, unfiltered, in
// file units); point_file.cpp filters it into a Scan. Not for use outside lib/io.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "rigcal/io/point_file.h"

namespace rigcal::detail {

struct RawCloud {
  std::string format;               ///< as PointFileStats::format
  std::vector<std::string> fields;  ///< every field name in file order
  std::size_t n = 0;                ///< number of points
  std::vector<float> x, y, z;       ///< [m]
  std::vector<float> intensity;     ///< empty when the file has none
  std::vector<double> time;         ///< raw file units; empty when none (or ignored)
  std::string time_field;           ///< name of the time field read
  std::vector<std::int32_t> label;  ///< plane_id; empty when none
};

/// Indices into a field list of the fields rigcal reads; -1 when absent.
struct FieldChoice {
  int x = -1, y = -1, z = -1, intensity = -1, time = -1, label = -1;
};

/// Picks x y z, intensity, time (per ReadOptions::time_field) and plane_id among `names`.
/// Throws Error(kData) naming `path` when x, y or z is missing or the requested time field is absent.
FieldChoice chooseFields(const std::vector<std::string>& names, const ReadOptions& options,
                         const std::string& path);

/// A plane_id value read as a number (ascii text, or an integer field) as int32. Throws
/// Error(kData) naming `path` and the point when it is NaN/Inf or outside the int32 range (the
/// cast would be undefined).
std::int32_t labelFromValue(double value, const std::string& path, std::size_t point);

/// The whole file as bytes. Throws Error(kData) when it cannot be opened or read.
std::string readWholeFile(const std::string& path);

RawCloud readPcd(const std::string& path, const ReadOptions& options);
RawCloud readPly(const std::string& path, const ReadOptions& options);
/// The same on the bytes of a file already in memory; `path` only names it in errors.
RawCloud readPcdBytes(const std::string& path, const std::string& bytes, const ReadOptions& options);
RawCloud readPlyBytes(const std::string& path, const std::string& bytes, const ReadOptions& options);

}  // namespace rigcal::detail

// Reading (and writing) one scan file: PCD ascii / binary / binary_compressed, PLY ascii / binary,
// KITTI .bin (float32 x y z i). The format is chosen by the extension (.pcd, .ply, .bin).
//
// Fields: x y z (required), optional intensity, optional per-point time (t | time | timestamp |
// offset_time, or the name given in ReadOptions), optional integer plane_id label (simulator).
// Points with a non-finite coordinate or time are dropped, then points at the origin, then points
// outside [min_range_m, max_range_m]; each is counted in PointFileStats.
//
// Errors: rigcal::Error (io/error.h), kind kData, message "<path>: <what was expected vs found>".
// Headers are validated against the file length before any body is read, so truncated files,
// count mismatches, wrong field sizes and absurd counts give an error, never a crash or a huge
// allocation.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "rigcal/core/scan.h"

namespace rigcal {

/// How the per-point time values of a file relate to the scan stamp.
enum class TimeReference {
  kAuto,      ///< absolute if the median |t| (in seconds) exceeds 1e6 s, else relative
  kRelative,  ///< t is already relative to the scan stamp
  kAbsolute,  ///< t is absolute; the scan stamp is subtracted
};

struct ReadOptions {
  /// Per-point time field: "" = first of t, time, timestamp, offset_time present;
  /// "none" = ignore time; any other name = that field, an error when absent.
  std::string time_field;
  double time_unit_s = 1.0;                         ///< seconds per unit of the time field [s]
  TimeReference time_reference = TimeReference::kAuto;
  /// Stamp written into Scan::stamp_ns [ns]. With absolute times and stamp_ns == 0 the stamp
  /// becomes the earliest point time.
  std::int64_t stamp_ns = 0;
  double min_range_m = 0.0;                                          ///< keep |p| >= this [m]
  double max_range_m = std::numeric_limits<double>::infinity();      ///< keep |p| <= this [m]
  double zero_range_m = 1e-6;  ///< points with |p| below this are "zero" (no return) [m]
  /// A median range above this is an error (coordinates in millimetres by mistake) [m].
  double max_median_range_m = 500.0;
  std::size_t min_valid_points = 0;  ///< fewer points kept than this is an error [points]
  std::size_t max_points = 100'000'000;  ///< header counts above this are rejected [points]
};

struct PointFileStats {
  std::string format;                 ///< "pcd-ascii", "pcd-binary", "pcd-binary_compressed",
                                      ///< "ply-ascii", "ply-binary_little_endian", ..., "kitti-bin"
  std::size_t points_read = 0;        ///< points in the file [points]
  std::size_t dropped_nonfinite = 0;  ///< NaN/Inf coordinate or time [points]
  std::size_t dropped_zero = 0;       ///< |p| < zero_range_m [points]
  std::size_t dropped_range = 0;      ///< outside [min_range_m, max_range_m] [points]
  std::size_t points_kept = 0;        ///< points in the Scan [points]
  std::string time_field;             ///< the time field used, or empty
  bool has_intensity = false;
  bool has_labels = false;
  std::vector<std::string> fields;    ///< every field name of the file, in file order
  std::vector<std::string> warnings;  ///< e.g. a time span implausible for one sweep
};

struct PointFileResult {
  Scan scan;
  PointFileStats stats;
};

/// Reads one scan file. Throws rigcal::Error (kData) naming the path.
PointFileResult readPointFile(const std::string& path, const ReadOptions& options = {});

/// The same on the bytes of a file already in memory (fuzzing, archives); `name` picks the format
/// by its extension and names the data in errors.
PointFileResult readPointBytes(const std::string& bytes, const std::string& name, const ReadOptions& options = {});

enum class PcdEncoding { kAscii, kBinary, kBinaryCompressed };

/// Writes a scan as PCD with fields x y z [intensity] [t (seconds, float64)] [plane_id (int32)],
/// whichever the scan has. Throws rigcal::Error (kData) when the file cannot be written.
void writePcd(const std::string& path, const Scan& scan, PcdEncoding encoding = PcdEncoding::kBinary);

/// Writes x y z [intensity] [t] [plane_id] as a PLY vertex element (binary little endian or ascii).
void writePly(const std::string& path, const Scan& scan, bool binary = true);

/// Writes KITTI .bin: float32 x y z intensity per point (intensity 0 when the scan has none).
void writeKittiBin(const std::string& path, const Scan& scan);

}  // namespace rigcal

// readPointFile: dispatch by extension, KITTI .bin, and the filtering of a RawCloud into a Scan;
// the writers. The PCD and PLY parsers are in pcd_file.cpp and ply_file.cpp.
#include "rigcal/io/point_file.h"

#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "rigcal/core/error.h"
#include "point_file_internal.h"

namespace rigcal {
namespace detail {

namespace {
[[noreturn]] void fail(const std::string& path, const std::string& detail) {
  throw Error(ErrorKind::kData, path, detail);
}

int find(const std::vector<std::string>& names, std::initializer_list<const char*> candidates) {
  for (const char* c : candidates)
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == c) return static_cast<int>(i);
  return -1;
}

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : " ") + n;
  return s;
}
}  // namespace

FieldChoice chooseFields(const std::vector<std::string>& names, const ReadOptions& options,
                         const std::string& path) {
  FieldChoice c;
  c.x = find(names, {"x"});
  c.y = find(names, {"y"});
  c.z = find(names, {"z"});
  if (c.x < 0 || c.y < 0 || c.z < 0)
    fail(path, "expected fields x y z, found: " + joined(names));
  c.intensity = find(names, {"intensity", "scalar_intensity", "scalar_Intensity", "reflectance", "i"});
  c.label = find(names, {"plane_id", "scalar_plane_id"});
  if (options.time_field.empty()) {
    c.time = find(names, {"t", "time", "timestamp", "offset_time"});
  } else if (options.time_field != "none") {
    c.time = find(names, {options.time_field.c_str()});
    if (c.time < 0)
      fail(path, "expected the time field '" + options.time_field + "' (capture.time_field), found: " +
                     joined(names));
  }
  return c;
}

std::int32_t labelFromValue(double value, const std::string& path, std::size_t point) {
  constexpr double kLo = std::numeric_limits<std::int32_t>::min(), kHi = std::numeric_limits<std::int32_t>::max();
  if (!(value >= kLo && value <= kHi))  // also false for NaN
    fail(path, "plane_id of point " + std::to_string(point) + " is " + std::to_string(value) +
                   ": expected an integer in the int32 range");
  return static_cast<std::int32_t>(value);
}

std::string readWholeFile(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) fail(path, "file not found");
  if (fs::is_directory(st)) fail(path, "expected a file, found a directory");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) fail(path, "cannot determine the file size: " + ec.message());
  constexpr std::uintmax_t kMaxBytes = std::uintmax_t(4) << 30;
  if (size > kMaxBytes) fail(path, "file of " + std::to_string(size) + " bytes exceeds the 4 GiB limit for one scan");
  if (size == 0) fail(path, "empty file (0 bytes): an interrupted copy or recording?");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, std::string("cannot open the file: ") + std::strerror(errno));
  std::string bytes(static_cast<std::size_t>(size), '\0');
  if (size > 0 && !in.read(bytes.data(), static_cast<std::streamsize>(size)))
    fail(path, "read failed after " + std::to_string(in.gcount()) + " of " + std::to_string(size) + " bytes");
  return bytes;
}

namespace {

RawCloud readKittiBytes(const std::string& path, const std::string& bytes, const ReadOptions& options) {
  if (bytes.size() % 16 != 0)
    fail(path, "KITTI .bin expects float32 x y z intensity records of 16 bytes; the file has " +
                   std::to_string(bytes.size()) + " bytes (" + std::to_string(bytes.size() % 16) +
                   " left over)");
  RawCloud raw;
  raw.format = "kitti-bin";
  raw.fields = {"x", "y", "z", "intensity"};
  raw.n = bytes.size() / 16;
  if (raw.n > options.max_points)
    fail(path, std::to_string(raw.n) + " points exceed the limit of " + std::to_string(options.max_points));
  raw.x.resize(raw.n);
  raw.y.resize(raw.n);
  raw.z.resize(raw.n);
  raw.intensity.resize(raw.n);
  for (std::size_t i = 0; i < raw.n; ++i) {
    float v[4];
    std::memcpy(v, bytes.data() + 16 * i, 16);
    raw.x[i] = v[0];
    raw.y[i] = v[1];
    raw.z[i] = v[2];
    raw.intensity[i] = v[3];
  }
  return raw;
}

std::string lowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return std::tolower(ch); });
  return ext;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

// Filters the raw cloud into a Scan: NaN/Inf, zero, range (in that order), time to seconds relative
// to the scan stamp.
PointFileResult finalize(const RawCloud& raw, const ReadOptions& o, const std::string& path) {
  PointFileResult r;
  PointFileStats& st = r.stats;
  st.format = raw.format;
  st.fields = raw.fields;
  st.points_read = raw.n;
  st.time_field = raw.time_field;
  st.has_intensity = !raw.intensity.empty();
  st.has_labels = !raw.label.empty();
  Scan& scan = r.scan;
  scan.stamp_ns = o.stamp_ns;
  const bool has_time = !raw.time.empty();

  // Per-point time in seconds and its reference.
  std::vector<double> t_s;
  double t_base_s = 0.0;
  if (has_time) {
    t_s.resize(raw.n);
    std::vector<double> finite;
    finite.reserve(raw.n);
    for (std::size_t i = 0; i < raw.n; ++i) {
      t_s[i] = raw.time[i] * o.time_unit_s;
      if (std::isfinite(t_s[i])) finite.push_back(t_s[i]);
    }
    bool absolute = o.time_reference == TimeReference::kAbsolute;
    if (o.time_reference == TimeReference::kAuto && !finite.empty()) {
      std::vector<double> abs_t(finite.size());
      std::transform(finite.begin(), finite.end(), abs_t.begin(), [](double v) { return std::abs(v); });
      absolute = median(abs_t) > 1e6;
    }
    if (absolute && !finite.empty()) {
      if (o.stamp_ns == 0) {  // the stamp becomes the earliest point; times relative to it are >= 0
        t_base_s = *std::min_element(finite.begin(), finite.end());
        scan.stamp_ns = std::llround(t_base_s * 1e9);
      } else {  // whole seconds first: t - s is exact in double, then the sub-second part
        const std::int64_t whole = o.stamp_ns / 1'000'000'000;
        const double frac_s = static_cast<double>(o.stamp_ns % 1'000'000'000) * 1e-9;
        for (double& t : t_s) t = (t - static_cast<double>(whole)) - frac_s;
      }
    }
  }

  // Millimetres-by-mistake guard on the median range of the finite, non-zero points.
  {
    std::vector<double> ranges;
    ranges.reserve(raw.n);
    for (std::size_t i = 0; i < raw.n; ++i) {
      const double r2 = double(raw.x[i]) * raw.x[i] + double(raw.y[i]) * raw.y[i] + double(raw.z[i]) * raw.z[i];
      if (std::isfinite(r2) && r2 >= o.zero_range_m * o.zero_range_m) ranges.push_back(std::sqrt(r2));
    }
    const double med = median(ranges);
    if (med > o.max_median_range_m)
      fail(path, "median range " + fmt(med) + " m exceeds " + fmt(o.max_median_range_m) +
                     " m: are the coordinates in millimetres? expected metres");
  }

  std::vector<std::size_t> keep;
  keep.reserve(raw.n);
  for (std::size_t i = 0; i < raw.n; ++i) {
    const double x = raw.x[i], y = raw.y[i], z = raw.z[i];
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z) || (has_time && !std::isfinite(t_s[i]))) {
      ++st.dropped_nonfinite;
      continue;
    }
    const double range = std::sqrt(x * x + y * y + z * z);
    if (range < o.zero_range_m) {
      ++st.dropped_zero;
      continue;
    }
    if (range < o.min_range_m || range > o.max_range_m) {
      ++st.dropped_range;
      continue;
    }
    keep.push_back(i);
  }
  st.points_kept = keep.size();
  if (keep.size() < o.min_valid_points)
    fail(path, "only " + std::to_string(keep.size()) + " valid points of " + std::to_string(raw.n) + " (" +
                   std::to_string(st.dropped_nonfinite) + " NaN/Inf, " + std::to_string(st.dropped_zero) +
                   " at the origin, " + std::to_string(st.dropped_range) + " outside [" + fmt(o.min_range_m) +
                   ", " + fmt(o.max_range_m) + "] m); at least " + std::to_string(o.min_valid_points) +
                   " required");

  const std::size_t n = keep.size();
  scan.points.resize(3, static_cast<Eigen::Index>(n));
  if (st.has_intensity) scan.intensity.resize(n);
  if (has_time) scan.time_s.resize(n);
  if (st.has_labels) scan.label.resize(n);
  double t_lo = 0.0, t_hi = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = keep[k];
    scan.points.col(static_cast<Eigen::Index>(k)) << raw.x[i], raw.y[i], raw.z[i];
    if (st.has_intensity) scan.intensity[k] = raw.intensity[i];
    if (st.has_labels) scan.label[k] = raw.label[i];
    if (has_time) {
      const double rel = t_s[i] - t_base_s;
      scan.time_s[k] = static_cast<float>(rel);
      t_lo = k == 0 ? rel : std::min(t_lo, rel);
      t_hi = k == 0 ? rel : std::max(t_hi, rel);
    }
  }
  if (has_time && n > 0) {
    if (t_hi - t_lo > 1.0)
      st.warnings.push_back("per-point time field '" + raw.time_field + "' spans " + fmt(t_hi - t_lo) +
                            " s within one scan; check capture.time_unit (one sweep lasts ~0.1 s)");
    if (std::max(std::abs(t_lo), std::abs(t_hi)) > 10.0)
      st.warnings.push_back("per-point times lie " + fmt(std::max(std::abs(t_lo), std::abs(t_hi))) +
                            " s from the scan stamp; check capture.time_reference and the file name stamp");
  }
  return r;
}

}  // namespace
}  // namespace detail

namespace {

// The extension of `path` (lowercase) after checking the options and that rigcal reads it.
std::string checkedExtension(const std::string& path, const ReadOptions& options) {
  if (!(options.time_unit_s > 0.0) || !std::isfinite(options.time_unit_s))
    throw Error(ErrorKind::kConfig, "time unit must be a positive number of seconds, got " +
                                        std::to_string(options.time_unit_s));
  const std::string ext = detail::lowerExtension(path);
  if (ext != ".pcd" && ext != ".ply" && ext != ".bin")
    throw Error(ErrorKind::kData, path, "unsupported extension '" + ext + "': expected .pcd, .ply or .bin");
  return ext;
}

PointFileResult readBytesAs(const std::string& ext, const std::string& path, const std::string& bytes,
                            const ReadOptions& options) {
  detail::RawCloud raw;
  if (ext == ".pcd")
    raw = detail::readPcdBytes(path, bytes, options);
  else if (ext == ".ply")
    raw = detail::readPlyBytes(path, bytes, options);
  else
    raw = detail::readKittiBytes(path, bytes, options);
  return detail::finalize(raw, options, path);
}

}  // namespace

PointFileResult readPointFile(const std::string& path, const ReadOptions& options) {
  const std::string ext = checkedExtension(path, options);
  return readBytesAs(ext, path, detail::readWholeFile(path), options);
}

PointFileResult readPointBytes(const std::string& bytes, const std::string& name, const ReadOptions& options) {
  const std::string ext = checkedExtension(name, options);
  return readBytesAs(ext, name, bytes, options);
}

// ---------------------------------------------------------------------------------------------
// Writers

namespace {

void failWrite(const std::string& path, const std::string& what) {
  throw Error(ErrorKind::kData, path, "cannot write: " + what);
}

void addField(pcl::PCLPointCloud2& cloud, const std::string& name, std::uint8_t datatype) {
  pcl::PCLPointField f;
  f.name = name;
  f.offset = cloud.point_step;
  f.datatype = datatype;
  f.count = 1;
  cloud.fields.push_back(f);
  cloud.point_step += static_cast<std::uint32_t>(pcl::getFieldSize(datatype));
}

}  // namespace

void writePcd(const std::string& path, const Scan& scan, PcdEncoding encoding) {
  pcl::PCLPointCloud2 cloud;
  cloud.height = 1;
  cloud.width = static_cast<std::uint32_t>(scan.size());
  cloud.is_dense = true;
  for (const char* n : {"x", "y", "z"}) addField(cloud, n, pcl::PCLPointField::FLOAT32);
  const bool has_i = scan.intensity.size() == scan.size() && !scan.intensity.empty();
  const bool has_t = scan.time_s.size() == scan.size() && !scan.time_s.empty();
  const bool has_l = scan.label.size() == scan.size() && !scan.label.empty();
  if (has_i) addField(cloud, "intensity", pcl::PCLPointField::FLOAT32);
  if (has_t) addField(cloud, "t", pcl::PCLPointField::FLOAT64);
  if (has_l) addField(cloud, "plane_id", pcl::PCLPointField::INT32);
  cloud.row_step = cloud.point_step * cloud.width;
  cloud.data.resize(static_cast<std::size_t>(cloud.row_step));
  for (std::size_t i = 0; i < scan.size(); ++i) {
    std::uint8_t* p = cloud.data.data() + i * cloud.point_step;
    const Eigen::Vector3f q = scan.points.col(static_cast<Eigen::Index>(i));
    std::memcpy(p, q.data(), 12);
    std::size_t off = 12;
    if (has_i) { std::memcpy(p + off, &scan.intensity[i], 4); off += 4; }
    if (has_t) { const double t = scan.time_s[i]; std::memcpy(p + off, &t, 8); off += 8; }
    if (has_l) { std::memcpy(p + off, &scan.label[i], 4); }
  }
  pcl::PCDWriter writer;
  int rc = 0;
  const Eigen::Vector4f origin = Eigen::Vector4f::Zero();
  const Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
  if (encoding == PcdEncoding::kBinaryCompressed)
    rc = writer.writeBinaryCompressed(path, cloud, origin, orientation);
  else if (encoding == PcdEncoding::kBinary)
    rc = writer.writeBinary(path, cloud, origin, orientation);
  else  // 17 significant digits: floats and doubles read back bit-exact
    rc = writer.writeASCII(path, cloud, origin, orientation, 17);
  if (rc != 0) failWrite(path, "PCL PCDWriter failed");
}

void writePly(const std::string& path, const Scan& scan, bool binary) {
  std::ofstream out(path, std::ios::binary);
  if (!out) failWrite(path, std::strerror(errno));
  const bool has_i = !scan.intensity.empty() && scan.intensity.size() == scan.size();
  const bool has_t = !scan.time_s.empty() && scan.time_s.size() == scan.size();
  const bool has_l = !scan.label.empty() && scan.label.size() == scan.size();
  out << "ply\nformat " << (binary ? "binary_little_endian" : "ascii") << " 1.0\n"
      << "comment written by rigcal\nelement vertex " << scan.size() << "\n"
      << "property float x\nproperty float y\nproperty float z\n";
  if (has_i) out << "property float intensity\n";
  if (has_t) out << "property double t\n";
  if (has_l) out << "property int plane_id\n";
  out << "end_header\n";
  out.precision(9);
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const Eigen::Vector3f p = scan.points.col(static_cast<Eigen::Index>(i));
    if (binary) {
      out.write(reinterpret_cast<const char*>(p.data()), 12);
      if (has_i) out.write(reinterpret_cast<const char*>(&scan.intensity[i]), 4);
      if (has_t) { const double t = scan.time_s[i]; out.write(reinterpret_cast<const char*>(&t), 8); }
      if (has_l) out.write(reinterpret_cast<const char*>(&scan.label[i]), 4);
    } else {
      out << p.x() << ' ' << p.y() << ' ' << p.z();
      if (has_i) out << ' ' << scan.intensity[i];
      if (has_t) out << ' ' << double(scan.time_s[i]);
      if (has_l) out << ' ' << scan.label[i];
      out << '\n';
    }
  }
  if (!out) failWrite(path, "write error");
}

void writeKittiBin(const std::string& path, const Scan& scan) {
  std::ofstream out(path, std::ios::binary);
  if (!out) failWrite(path, std::strerror(errno));
  const bool has_i = scan.intensity.size() == scan.size();
  for (std::size_t i = 0; i < scan.size(); ++i) {
    float v[4] = {scan.points(0, Eigen::Index(i)), scan.points(1, Eigen::Index(i)),
                  scan.points(2, Eigen::Index(i)), has_i ? scan.intensity[i] : 0.0f};
    out.write(reinterpret_cast<const char*>(v), 16);
  }
  if (!out) failWrite(path, "write error");
}

}  // namespace rigcal

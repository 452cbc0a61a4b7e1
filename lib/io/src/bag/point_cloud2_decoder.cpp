// sensor_msgs/PointCloud2 (ROS 1: http://docs.ros.org/api/sensor_msgs/html/msg/PointCloud2.html;
// ROS 2 sensor_msgs/msg/PointCloud2, same fields):
//   Header header; uint32 height; uint32 width; PointField[] fields; bool is_bigendian;
//   uint32 point_step; uint32 row_step; uint8[] data; bool is_dense
// PointField: string name; uint32 offset; uint8 datatype (1 INT8, 2 UINT8, 3 INT16, 4 UINT16,
// 5 INT32, 6 UINT32, 7 FLOAT32, 8 FLOAT64); uint32 count. Point (row r, column c) starts at byte
// r * row_step + c * point_step of data; is_bigendian is the byte order of data (not of the CDR).
#include <cmath>
#include <cstring>
#include <vector>

#include "message_header.h"
#include "rigcal/io/bag/scan_decoder.h"

namespace rigcal::bag {

namespace {

struct Field {
  std::string name;
  std::uint32_t offset = 0, count = 0;
  std::uint8_t datatype = 0;
  std::size_t field_pos = 0;  ///< where its PointField lies in the message, for errors
};

std::size_t sizeOf(std::uint8_t datatype) {
  static const std::size_t sizes[] = {0, 1, 1, 2, 2, 4, 4, 4, 8};
  return datatype >= 1 && datatype <= 8 ? sizes[datatype] : 0;
}

/// Reads one field value of a point as double.
struct FieldReader {
  std::uint32_t offset = 0;
  std::uint8_t datatype = 0;
  bool swap = false;

  template <class T>
  T load(const char* p) const {
    unsigned char b[sizeof(T)];
    std::memcpy(b, p + offset, sizeof(T));
    if (swap)
      for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    T v;
    std::memcpy(&v, b, sizeof(T));
    return v;
  }
  double operator()(const char* p) const {
    switch (datatype) {
      case 1: return load<std::int8_t>(p);
      case 2: return load<std::uint8_t>(p);
      case 3: return load<std::int16_t>(p);
      case 4: return load<std::uint16_t>(p);
      case 5: return load<std::int32_t>(p);
      case 6: return load<std::uint32_t>(p);
      case 7: return load<float>(p);
      default: return load<double>(p);
    }
  }
};

const Field* find(const std::vector<Field>& fields, const char* name) {
  for (const auto& f : fields)
    if (f.name == name) return &f;
  return nullptr;
}

struct TimeRule {
  const Field* field = nullptr;
  TimeUnit unit = TimeUnit::kSeconds;
  bool absolute = false;
  bool auto_unit = false;  ///< `timestamp`: seconds unless |value| > 1e12 (then ns)
};

TimeRule timeRule(const std::vector<Field>& fields, const ScanDecodeOptions& o, const Cursor& c) {
  TimeRule r;
  if (o.time_field == "none") return r;
  if (!o.time_field.empty()) {
    r.field = find(fields, o.time_field.c_str());
    if (!r.field) c.failAt(0, "PointCloud2 has no time field '" + o.time_field + "'");
    r.unit = o.time_unit;
    r.absolute = o.time_absolute;
    return r;
  }
  if ((r.field = find(fields, "time"))) return r;
  if ((r.field = find(fields, "t")) || (r.field = find(fields, "offset_time"))) {
    r.unit = TimeUnit::kNanoseconds;
    return r;
  }
  if ((r.field = find(fields, "timestamp"))) {
    r.absolute = true;
    r.auto_unit = true;
  }
  return r;
}

}  // namespace

Scan decodePointCloud2(std::string_view data, MessageEncoding enc, const ByteOrigin& origin,
                       const ScanDecodeOptions& options) {
  Cursor c = messageCursor(data, enc, origin, "PointCloud2");
  Scan scan;
  scan.stamp_ns = readHeaderStamp(c, enc);
  const std::uint32_t height = c.u32("PointCloud2 height");
  const std::uint32_t width = c.u32("PointCloud2 width");
  const std::uint32_t nfields = c.u32("PointCloud2 fields count");
  if (nfields > c.remaining() / 9) c.fail("PointCloud2 claims " + std::to_string(nfields) + " fields, more than the message holds");
  std::vector<Field> fields(nfields);
  for (auto& f : fields) {
    f.field_pos = c.pos();
    f.name = readString(c, enc, "PointField name");
    f.offset = c.u32("PointField offset");
    f.datatype = c.u8("PointField datatype");
    f.count = c.u32("PointField count");
  }
  const bool big = c.u8("PointCloud2 is_bigendian") != 0;
  const std::uint32_t point_step = c.u32("PointCloud2 point_step");
  const std::uint32_t row_step = c.u32("PointCloud2 row_step");
  const std::size_t data_pos = c.pos();
  const std::string_view cloud = c.prefixed32("PointCloud2 data");
  if (!c.atEnd()) c.u8("PointCloud2 is_dense");

  for (const auto& f : fields) {
    const std::size_t s = sizeOf(f.datatype);
    if (s == 0) c.failAt(f.field_pos, "PointField '" + f.name + "' has unknown datatype " + std::to_string(f.datatype));
    const std::uint64_t end = f.offset + static_cast<std::uint64_t>(s) * std::max<std::uint32_t>(f.count, 1);
    if (end > point_step)
      c.failAt(f.field_pos, "point_step too small: PointField '" + f.name + "' ends at byte " + std::to_string(end) +
                                " of a point, point_step is " + std::to_string(point_step));
  }
  const Field* fx = find(fields, "x");
  const Field* fy = find(fields, "y");
  const Field* fz = find(fields, "z");
  if (!fx || !fy || !fz) c.failAt(data_pos, "PointCloud2 lacks an x, y or z field");
  for (const Field* f : {fx, fy, fz})
    if (f->datatype != 7 && f->datatype != 8)
      c.failAt(f->field_pos, "PointField '" + f->name + "' is datatype " + std::to_string(f->datatype) +
                                 ", expected FLOAT32 (7) or FLOAT64 (8)");
  if (static_cast<std::uint64_t>(width) * point_step > row_step)
    c.failAt(data_pos, "row_step " + std::to_string(row_step) + " is less than width " + std::to_string(width) +
                           " x point_step " + std::to_string(point_step));
  const std::uint64_t need = static_cast<std::uint64_t>(height) * row_step;
  if (cloud.size() < need)
    c.failAt(data_pos, "mismatched sizes: data holds " + std::to_string(cloud.size()) + " bytes, height " +
                           std::to_string(height) + " x row_step " + std::to_string(row_step) + " needs " +
                           std::to_string(need));

  // The point bytes follow is_bigendian, whatever the CDR byte order; rigcal runs on little-endian
  // hosts (x86-64, aarch64), so big-endian data is byte-swapped.
  const bool sw = big;
  const FieldReader rx{fx->offset, fx->datatype, sw}, ry{fy->offset, fy->datatype, sw}, rz{fz->offset, fz->datatype, sw};
  const Field* fi = find(fields, "intensity");
  if (!fi) fi = find(fields, "reflectivity");
  const TimeRule tr = timeRule(fields, options, c);
  const FieldReader ri{fi ? fi->offset : 0, fi ? fi->datatype : std::uint8_t{0}, sw};
  const FieldReader rt{tr.field ? tr.field->offset : 0, tr.field ? tr.field->datatype : std::uint8_t{0}, sw};
  const double stamp_sec = static_cast<double>(scan.stamp_ns / 1000000000);
  const double stamp_frac = static_cast<double>(scan.stamp_ns % 1000000000) * 1e-9;

  if (width == 0 || height == 0) return scan;  // empty (row_step may be 0: no row loop over height)
  const std::size_t n = static_cast<std::size_t>(height) * width;
  scan.points.resize(3, static_cast<Eigen::Index>(n));
  if (fi) scan.intensity.reserve(n);
  if (tr.field) scan.time_s.reserve(n);
  Eigen::Index k = 0;
  for (std::uint32_t row = 0; row < height; ++row) {
    const char* p = cloud.data() + static_cast<std::size_t>(row) * row_step;
    for (std::uint32_t col = 0; col < width; ++col, p += point_step) {
      const double x = rx(p), y = ry(p), z = rz(p);
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) continue;
      scan.points.col(k++) = Eigen::Vector3f(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
      if (fi) scan.intensity.push_back(static_cast<float>(ri(p)));
      if (!tr.field) continue;
      const double v = rt(p);
      double dt;
      if (!tr.absolute) dt = tr.unit == TimeUnit::kNanoseconds ? v * 1e-9 : v;
      else if (tr.unit == TimeUnit::kNanoseconds || (tr.auto_unit && std::fabs(v) > 1e12))
        dt = (v - static_cast<double>(scan.stamp_ns)) * 1e-9;
      else
        dt = (v - stamp_sec) - stamp_frac;
      scan.time_s.push_back(static_cast<float>(dt));
    }
  }
  scan.points.conservativeResize(3, k);
  return scan;
}

}  // namespace rigcal::bag

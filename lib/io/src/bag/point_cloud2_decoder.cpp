// sensor_msgs/PointCloud2 (ROS 1: http://docs.ros.org/api/sensor_msgs/html/msg/PointCloud2.html;
// ROS 2 sensor_msgs/msg/PointCloud2, same fields):
//   Header header; uint32 height; uint32 width; PointField[] fields; bool is_bigendian;
//   uint32 point_step; uint32 row_step; uint8[] data; bool is_dense
// PointField: string name; uint32 offset; uint8 datatype (1 INT8, 2 UINT8, 3 INT16, 4 UINT16,
// 5 INT32, 6 UINT32, 7 FLOAT32, 8 FLOAT64); uint32 count. Point (row r, column c) starts at byte
// r * row_step + c * point_step of data; is_bigendian is the byte order of data (not of the CDR).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "message_header.h"
#include "rigcal/core/error.h"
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

/// A PointCloud2 up to its point bytes, checked: everything decoding the points needs.
struct Cloud {
  Scan scan;  ///< stamp only
  std::uint32_t height = 0, width = 0, point_step = 0, row_step = 0;
  std::vector<Field> fields;
  const Field* fi = nullptr;
  TimeRule tr;
  FieldReader rx, ry, rz, ri, rt;
  std::size_t cloud_pos = 0;     ///< the first point byte, in the message
  std::uint64_t cloud_size = 0;  ///< the data array's length [bytes]
};

/// Parses the message on `c` through the data array's length. With `whole` (c holds the whole
/// message) also steps over the point bytes and is_dense, as the message must hold them; without,
/// the caller checks that the message is long enough. Throws the named errors.
void parseCloud(Cursor& c, MessageEncoding enc, const ScanDecodeOptions& options, bool whole, Cloud& out) {
  Scan& scan = out.scan;
  scan.stamp_ns = readHeaderStamp(c, enc);
  const std::uint32_t height = c.u32("PointCloud2 height");
  const std::uint32_t width = c.u32("PointCloud2 width");
  const std::uint32_t nfields = c.u32("PointCloud2 fields count");
  if (nfields > c.remaining() / 9) c.fail("PointCloud2 claims " + std::to_string(nfields) + " fields, more than the message holds");
  std::vector<Field>& fields = out.fields;
  fields.resize(nfields);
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
  out.cloud_size = c.u32("PointCloud2 data");
  out.cloud_pos = c.pos();
  if (whole) {
    c.skip(out.cloud_size, "PointCloud2 data");
    if (!c.atEnd()) c.u8("PointCloud2 is_dense");
  }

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
  if (out.cloud_size < need)
    c.failAt(data_pos, "mismatched sizes: data holds " + std::to_string(out.cloud_size) + " bytes, height " +
                           std::to_string(height) + " x row_step " + std::to_string(row_step) + " needs " +
                           std::to_string(need));

  // The point bytes follow is_bigendian, whatever the CDR byte order; rigcal runs on little-endian
  // hosts (x86-64, aarch64), so big-endian data is byte-swapped.
  const bool sw = big;
  out.rx = {fx->offset, fx->datatype, sw};
  out.ry = {fy->offset, fy->datatype, sw};
  out.rz = {fz->offset, fz->datatype, sw};
  out.fi = find(fields, "intensity");
  if (!out.fi) out.fi = find(fields, "reflectivity");
  out.tr = timeRule(fields, options, c);
  out.ri = {out.fi ? out.fi->offset : 0, out.fi ? out.fi->datatype : std::uint8_t{0}, sw};
  out.rt = {out.tr.field ? out.tr.field->offset : 0, out.tr.field ? out.tr.field->datatype : std::uint8_t{0}, sw};
  out.height = height;
  out.width = width;
  out.point_step = point_step;
  out.row_step = row_step;
}

/// Sizes the scan for every point of the cloud (shrunk by finishPoints to the finite ones).
void startPoints(Cloud& cl) {
  const std::size_t n = static_cast<std::size_t>(cl.height) * cl.width;
  cl.scan.points.resize(3, static_cast<Eigen::Index>(n));
  if (cl.fi) cl.scan.intensity.reserve(n);
  if (cl.tr.field) cl.scan.time_s.reserve(n);
}

/// Appends `count` consecutive points starting at `p` (point_step apart); `k` counts the kept ones.
void addPoints(Cloud& cl, const char* p, std::uint32_t count, Eigen::Index& k) {
  Scan& scan = cl.scan;
  const TimeRule& tr = cl.tr;
  const double stamp_sec = static_cast<double>(scan.stamp_ns / 1000000000);
  const double stamp_frac = static_cast<double>(scan.stamp_ns % 1000000000) * 1e-9;
  for (std::uint32_t i = 0; i < count; ++i, p += cl.point_step) {
    const double x = cl.rx(p), y = cl.ry(p), z = cl.rz(p);
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) continue;
    scan.points.col(k++) = Eigen::Vector3f(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
    if (cl.fi) scan.intensity.push_back(static_cast<float>(cl.ri(p)));
    if (!tr.field) continue;
    const double v = cl.rt(p);
    double dt;
    if (!tr.absolute) dt = tr.unit == TimeUnit::kNanoseconds ? v * 1e-9 : v;
    else if (tr.unit == TimeUnit::kNanoseconds || (tr.auto_unit && std::fabs(v) > 1e12))
      dt = (v - static_cast<double>(scan.stamp_ns)) * 1e-9;
    else
      dt = (v - stamp_sec) - stamp_frac;
    scan.time_s.push_back(static_cast<float>(dt));
  }
}

}  // namespace

Scan decodePointCloud2(std::string_view data, MessageEncoding enc, const ByteOrigin& origin,
                       const ScanDecodeOptions& options) {
  Cursor c = messageCursor(data, enc, origin, "PointCloud2");
  Cloud cl;
  parseCloud(c, enc, options, true, cl);
  if (cl.width == 0 || cl.height == 0) return std::move(cl.scan);  // empty (row_step may be 0: no row loop)
  startPoints(cl);
  Eigen::Index k = 0;
  const char* cloud = c.data().data() + cl.cloud_pos;
  for (std::uint32_t row = 0; row < cl.height; ++row)
    addPoints(cl, cloud + static_cast<std::size_t>(row) * cl.row_step, cl.width, k);
  cl.scan.points.conservativeResize(3, k);
  return std::move(cl.scan);
}

Scan decodePointCloud2(const MessageBody& body, MessageEncoding enc, const ByteOrigin& origin,
                       const ScanDecodeOptions& options) {
  // The head (everything before the point bytes: header, frame id, fields) is parsed from the
  // first bytes; a message this path cannot take (a head longer than that, or anything malformed)
  // is read whole and decoded by the whole-message decoder, which names the error.
  constexpr std::uint64_t kHeadBytes = 64 * 1024;
  const std::uint64_t slice = std::max<std::uint64_t>(body.slice_bytes, 1);
  Cloud cl;
  std::string buffer;
  bool sliced = false;
  try {
    Cursor c = messageCursor(body.read(0, std::min(body.size(), kHeadBytes), buffer), enc, origin, "PointCloud2");
    parseCloud(c, enc, options, false, cl);
    sliced = cl.cloud_size <= body.size() - std::min<std::uint64_t>(body.size(), cl.cloud_pos);
  } catch (const Error&) {
    sliced = false;
  }
  if (!sliced) {
    std::string all;
    return decodePointCloud2(body.read(0, body.size(), all), enc, origin, options);
  }
  if (cl.width == 0 || cl.height == 0) return std::move(cl.scan);
  startPoints(cl);
  Eigen::Index k = 0;
  const std::uint32_t per_slice =
      static_cast<std::uint32_t>(std::clamp<std::uint64_t>(slice / cl.point_step, 1, cl.width));
  for (std::uint32_t row = 0; row < cl.height; ++row)
    for (std::uint32_t col = 0; col < cl.width; col += per_slice) {
      const std::uint32_t count = std::min(per_slice, cl.width - col);
      const std::uint64_t at = cl.cloud_pos + static_cast<std::uint64_t>(row) * cl.row_step +
                               static_cast<std::uint64_t>(col) * cl.point_step;
      addPoints(cl, body.read(at, static_cast<std::uint64_t>(count) * cl.point_step, buffer).data(), count, k);
    }
  cl.scan.points.conservativeResize(3, k);
  return std::move(cl.scan);
}

}  // namespace rigcal::bag

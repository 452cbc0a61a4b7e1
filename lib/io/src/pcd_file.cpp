// PCD reader: the header is parsed and checked against the file length here, before anything is
// allocated; ascii bodies are parsed here (line-numbered errors), binary and binary_compressed bodies
// go through PCL's PCDReader into a pcl::PCLPointCloud2 (PCL does the LZF decompression and the
// column-to-row reordering), from which the fields are read by name, offset and datatype.
#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <set>
#include <sstream>

#include "rigcal/core/error.h"
#include "point_file_internal.h"

namespace rigcal::detail {
namespace {

constexpr std::size_t kMaxHeaderBytes = 64 * 1024;
constexpr std::uint64_t kMaxFieldCount = 1 << 16;

struct PcdField {
  std::string name;
  int size = 0;     // bytes per element
  char type = 0;    // I, U, F
  int count = 1;
};

struct PcdHeader {
  std::vector<PcdField> fields;
  std::uint64_t width = 0, height = 1, points = 0;
  bool has_points = false;
  std::string data;          // ascii | binary | binary_compressed
  std::size_t data_offset = 0;
  std::size_t point_size = 0;   // bytes of one point
  std::size_t values_per_point = 0;
};

[[noreturn]] void fail(const std::string& path, const std::string& detail) {
  throw Error(ErrorKind::kData, path, detail);
}

std::vector<std::string> tokens(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  for (std::string t; in >> t;) out.push_back(t);
  return out;
}

std::uint64_t parseCount(const std::string& path, int line_no, const std::string& key,
                         const std::string& text) {
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos || text.size() > 18)
    fail(path, "header line " + std::to_string(line_no) + ": " + key +
                   " expects a non-negative integer, found '" + text + "'");
  return std::stoull(text);
}

PcdHeader parseHeader(const std::string& path, const std::string& bytes, const ReadOptions& options) {
  PcdHeader h;
  std::vector<std::string> names, sizes, types, counts;
  bool have_width = false, have_data = false;
  std::size_t pos = 0;
  int line_no = 0;
  while (pos < bytes.size() && pos < kMaxHeaderBytes) {
    std::size_t end = bytes.find('\n', pos);
    const bool last = end == std::string::npos;
    if (last) end = bytes.size();
    std::string line = bytes.substr(pos, end - pos);
    pos = last ? end : end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto t = tokens(line);
    if (t.empty() || t[0][0] == '#') continue;
    const std::string& key = t[0];
    const std::vector<std::string> rest(t.begin() + 1, t.end());
    auto single = [&]() -> const std::string& {
      if (rest.size() != 1)
        fail(path, "header line " + std::to_string(line_no) + ": " + key + " expects one value, found " +
                       std::to_string(rest.size()));
      return rest[0];
    };
    if (key == "VERSION") {
    } else if (key == "FIELDS" || key == "COLUMNS") {
      names = rest;
    } else if (key == "SIZE") {
      sizes = rest;
    } else if (key == "TYPE") {
      types = rest;
    } else if (key == "COUNT") {
      counts = rest;
    } else if (key == "WIDTH") {
      h.width = parseCount(path, line_no, key, single());
      have_width = true;
    } else if (key == "HEIGHT") {
      h.height = parseCount(path, line_no, key, single());
    } else if (key == "VIEWPOINT") {
    } else if (key == "POINTS") {
      h.points = parseCount(path, line_no, key, single());
      h.has_points = true;
    } else if (key == "DATA") {
      h.data = single();
      h.data_offset = pos;
      have_data = true;
      break;
    } else {
      fail(path, "header line " + std::to_string(line_no) + ": unknown PCD header keyword '" +
                     key.substr(0, 40) + "' (is this a PCD file?)");
    }
  }
  if (!have_data) fail(path, "no DATA line within the first 64 KiB: not a PCD file or a corrupted header");
  if (h.data != "ascii" && h.data != "binary" && h.data != "binary_compressed")
    fail(path, "DATA expects ascii, binary or binary_compressed, found '" + h.data + "'");
  if (names.empty()) fail(path, "header has no FIELDS line");
  if (sizes.size() != names.size() || types.size() != names.size())
    fail(path, "header lists " + std::to_string(names.size()) + " FIELDS but " +
                   std::to_string(sizes.size()) + " SIZE and " + std::to_string(types.size()) + " TYPE entries");
  if (!counts.empty() && counts.size() != names.size())
    fail(path, "header lists " + std::to_string(names.size()) + " FIELDS but " +
                   std::to_string(counts.size()) + " COUNT entries");
  if (!have_width) fail(path, "header has no WIDTH line");
  if (h.width > options.max_points || h.height > options.max_points ||
      (h.height != 0 && h.width > options.max_points / h.height))
    fail(path, "header WIDTH x HEIGHT = " + std::to_string(h.width) + " x " + std::to_string(h.height) +
                   " exceeds the limit of " + std::to_string(options.max_points) + " points");
  if (!h.has_points) h.points = h.width * h.height;
  if (h.points != h.width * h.height)
    fail(path, "header POINTS " + std::to_string(h.points) + " does not match WIDTH x HEIGHT = " +
                   std::to_string(h.width) + " x " + std::to_string(h.height));

  std::set<std::string> seen;
  for (std::size_t i = 0; i < names.size(); ++i) {
    PcdField f;
    f.name = names[i];
    const std::string where = "field '" + f.name + "': ";
    if (f.name != "_" && !seen.insert(f.name).second) fail(path, where + "appears twice in FIELDS");
    if (sizes[i] != "1" && sizes[i] != "2" && sizes[i] != "4" && sizes[i] != "8")
      fail(path, where + "SIZE expects 1, 2, 4 or 8 bytes, found '" + sizes[i] + "'");
    f.size = std::stoi(sizes[i]);
    if (types[i].size() != 1 || std::string("IUF").find(types[i][0]) == std::string::npos)
      fail(path, where + "TYPE expects I, U or F, found '" + types[i] + "'");
    f.type = types[i][0];
    if (f.type == 'F' && f.size != 4 && f.size != 8)
      fail(path, where + "TYPE F expects SIZE 4 or 8, found " + sizes[i]);
    if (f.type != 'F' && f.size == 8)
      fail(path, where + "64-bit integer fields are not supported (TYPE " + types[i] + " SIZE 8)");
    const std::uint64_t count = counts.empty() ? 1 : parseCount(path, 0, "COUNT", counts[i]);
    if (count < 1 || count > kMaxFieldCount)
      fail(path, where + "COUNT expects 1.." + std::to_string(kMaxFieldCount) + ", found " + counts[i]);
    f.count = static_cast<int>(count);
    h.point_size += static_cast<std::size_t>(f.size) * f.count;
    h.values_per_point += f.count;
    h.fields.push_back(f);
  }
  return h;
}

// Reads the value of element 0 of a field at byte `p`, as double.
double valueAt(const std::uint8_t* p, std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8: { std::int8_t v; std::memcpy(&v, p, 1); return v; }
    case pcl::PCLPointField::UINT8: { std::uint8_t v; std::memcpy(&v, p, 1); return v; }
    case pcl::PCLPointField::INT16: { std::int16_t v; std::memcpy(&v, p, 2); return v; }
    case pcl::PCLPointField::UINT16: { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
    case pcl::PCLPointField::INT32: { std::int32_t v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::UINT32: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::FLOAT32: { float v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::FLOAT64: { double v; std::memcpy(&v, p, 8); return v; }
    default: return std::numeric_limits<double>::quiet_NaN();
  }
}

void allocate(RawCloud& raw, const FieldChoice& c) {
  raw.x.resize(raw.n);
  raw.y.resize(raw.n);
  raw.z.resize(raw.n);
  if (c.intensity >= 0) raw.intensity.resize(raw.n);
  if (c.time >= 0) raw.time.resize(raw.n);
  if (c.label >= 0) raw.label.resize(raw.n);
}

void checkLabelType(const std::string& path, const PcdField& f) {
  if (f.type == 'F') fail(path, "field '" + f.name + "' expects an integer TYPE (I or U), found F");
}

void readAsciiBody(const std::string& path, const std::string& bytes, const PcdHeader& h,
                   const FieldChoice& c, RawCloud& raw) {
  // A point needs at least one character and one separator per value.
  const std::size_t remaining = bytes.size() - h.data_offset;
  if (h.points > 0 && h.points * h.values_per_point * 2 - 1 > remaining)
    fail(path, "truncated: header says " + std::to_string(h.points) + " points of " +
                   std::to_string(h.values_per_point) + " values, but the ascii body has only " +
                   std::to_string(remaining) + " bytes");
  // Token index of element 0 of each field.
  std::vector<std::size_t> first(h.fields.size());
  for (std::size_t i = 0, k = 0; i < h.fields.size(); k += h.fields[i].count, ++i) first[i] = k;
  allocate(raw, c);

  std::size_t pos = h.data_offset, point = 0;
  int line_no = 0;
  // Header line count, so errors give the line number of the file.
  for (std::size_t i = 0; i < h.data_offset; ++i) line_no += bytes[i] == '\n';
  std::vector<double> values(h.values_per_point);
  while (pos < bytes.size()) {
    std::size_t end = bytes.find('\n', pos);
    if (end == std::string::npos) end = bytes.size();
    const char* s = bytes.data() + pos;
    const char* e = bytes.data() + end;
    pos = end + 1;
    ++line_no;
    while (s < e && std::isspace(static_cast<unsigned char>(*s))) ++s;
    if (s == e) continue;
    if (point >= h.points)
      fail(path, "line " + std::to_string(line_no) + ": header says " + std::to_string(h.points) +
                     " points, the body has more");
    std::string line(s, e);
    const char* q = line.c_str();
    std::size_t k = 0;
    for (;; ++k) {
      while (*q == ' ' || *q == '\t' || *q == '\r') ++q;
      if (*q == '\0') break;
      if (k == h.values_per_point)
        fail(path, "line " + std::to_string(line_no) + ": expected " + std::to_string(h.values_per_point) +
                       " values, found more");
      char* after = nullptr;
      errno = 0;
      values[k] = std::strtod(q, &after);
      if (after == q || (*after != '\0' && *after != ' ' && *after != '\t' && *after != '\r'))
        fail(path, "line " + std::to_string(line_no) + ": value " + std::to_string(k + 1) +
                       " is not a number");
      q = after;
    }
    if (k != h.values_per_point)
      fail(path, "line " + std::to_string(line_no) + ": expected " + std::to_string(h.values_per_point) +
                     " values, found " + std::to_string(k));
    raw.x[point] = static_cast<float>(values[first[c.x]]);
    raw.y[point] = static_cast<float>(values[first[c.y]]);
    raw.z[point] = static_cast<float>(values[first[c.z]]);
    if (c.intensity >= 0) raw.intensity[point] = static_cast<float>(values[first[c.intensity]]);
    if (c.time >= 0) raw.time[point] = values[first[c.time]];
    if (c.label >= 0) raw.label[point] = labelFromValue(values[first[c.label]], path, point);
    ++point;
  }
  if (point != h.points)
    fail(path, "truncated: header says " + std::to_string(h.points) + " points, the ascii body has " +
                   std::to_string(point));
}

void readBinaryBody(const std::string& path, const std::string& bytes, const PcdHeader& h,
                    const FieldChoice& c, RawCloud& raw) {
  const std::size_t remaining = bytes.size() - h.data_offset;
  const std::uint64_t expected = h.points * h.point_size;
  const bool compressed = h.data == "binary_compressed";
  if (!compressed && remaining < expected)
    fail(path, "truncated: header says " + std::to_string(h.points) + " points of " +
                   std::to_string(h.point_size) + " bytes = " + std::to_string(expected) +
                   " bytes, the file has " + std::to_string(remaining) + " bytes after the header");
  if (compressed) {
    for (const auto& f : h.fields)
      if (f.name == "_")
        fail(path, "padding field '_' in a binary_compressed file: not supported (PCL writes none)");
    if (remaining < 8)
      fail(path, "truncated: binary_compressed body needs an 8-byte size header, the file has " +
                     std::to_string(remaining) + " bytes after the header");
    std::uint32_t compressed_size = 0, uncompressed_size = 0;
    std::memcpy(&compressed_size, bytes.data() + h.data_offset, 4);
    std::memcpy(&uncompressed_size, bytes.data() + h.data_offset + 4, 4);
    if (uncompressed_size != expected)
      fail(path, "binary_compressed body says " + std::to_string(uncompressed_size) +
                     " uncompressed bytes, the header implies " + std::to_string(h.points) + " points x " +
                     std::to_string(h.point_size) + " bytes = " + std::to_string(expected));
    if (compressed_size == 0 || compressed_size > remaining - 8)
      fail(path, "truncated: binary_compressed body says " + std::to_string(compressed_size) +
                     " compressed bytes, the file has " + std::to_string(remaining - 8) + " after the size header");
  }

  // The header is consistent with the file: let PCL read it (sizes now bounded by the file length).
  pcl::PCLPointCloud2 cloud;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0, data_type = 0;
  unsigned int data_idx = 0;
  pcl::PCDReader reader;
  // Our message replaces PCL's console output for a bad body (restored on every exit path).
  struct QuietPcl {
    pcl::console::VERBOSITY_LEVEL saved = pcl::console::getVerbosityLevel();
    QuietPcl() { pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS); }
    ~QuietPcl() { pcl::console::setVerbosityLevel(saved); }
  } quiet;
  try {
    std::istringstream header_stream(bytes.substr(0, h.data_offset), std::ios::binary);
    if (reader.readHeader(header_stream, cloud, origin, orientation, version, data_type, data_idx) < 0)
      fail(path, "PCL rejected the PCD header");
    if (static_cast<std::uint64_t>(cloud.width) * cloud.height != h.points || cloud.point_step != h.point_size)
      fail(path, "PCL read the header as " + std::to_string(cloud.width * cloud.height) + " points of " +
                     std::to_string(cloud.point_step) + " bytes, expected " + std::to_string(h.points) +
                     " of " + std::to_string(h.point_size));
    const auto* body = reinterpret_cast<const unsigned char*>(bytes.data());
    if (reader.readBodyBinary(body, cloud, version, compressed, static_cast<unsigned int>(h.data_offset)) < 0)
      fail(path, "corrupted " + h.data + " body (PCL could not decode it)");
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    fail(path, std::string("PCL failed reading the body: ") + e.what());
  }
  if (cloud.data.size() < expected)
    fail(path, "decoded body has " + std::to_string(cloud.data.size()) + " bytes, expected " +
                   std::to_string(expected));

  auto field = [&](int index) -> const pcl::PCLPointField& {
    for (const auto& f : cloud.fields)
      if (f.name == h.fields[index].name) return f;
    fail(path, "PCL lost field '" + h.fields[index].name + "'");
  };
  allocate(raw, c);
  const std::uint8_t* data = cloud.data.data();
  const std::size_t step = cloud.point_step;
  auto column = [&](int index, auto&& store) {
    if (index < 0) return;
    const auto& f = field(index);
    if (f.offset + pcl::getFieldSize(f.datatype) > step) fail(path, "field '" + f.name + "' outside the point");
    for (std::size_t i = 0; i < raw.n; ++i) store(i, valueAt(data + i * step + f.offset, f.datatype));
  };
  column(c.x, [&](std::size_t i, double v) { raw.x[i] = static_cast<float>(v); });
  column(c.y, [&](std::size_t i, double v) { raw.y[i] = static_cast<float>(v); });
  column(c.z, [&](std::size_t i, double v) { raw.z[i] = static_cast<float>(v); });
  column(c.intensity, [&](std::size_t i, double v) { raw.intensity[i] = static_cast<float>(v); });
  column(c.time, [&](std::size_t i, double v) { raw.time[i] = v; });
  column(c.label, [&](std::size_t i, double v) { raw.label[i] = labelFromValue(v, path, i); });
}

}  // namespace

RawCloud readPcd(const std::string& path, const ReadOptions& options) {
  return readPcdBytes(path, readWholeFile(path), options);
}

RawCloud readPcdBytes(const std::string& path, const std::string& bytes, const ReadOptions& options) {
  const PcdHeader h = parseHeader(path, bytes, options);
  RawCloud raw;
  raw.format = "pcd-" + h.data;
  for (const auto& f : h.fields) raw.fields.push_back(f.name);
  const FieldChoice c = chooseFields(raw.fields, options, path);
  for (int index : {c.x, c.y, c.z})
    if (h.fields[index].count != 1)
      fail(path, "field '" + h.fields[index].name + "' expects COUNT 1, found " +
                     std::to_string(h.fields[index].count));
  if (c.label >= 0) checkLabelType(path, h.fields[c.label]);
  if (c.time >= 0) raw.time_field = h.fields[c.time].name;
  raw.n = h.points;
  if (raw.n == 0) {
    allocate(raw, c);
    return raw;
  }
  if (h.data == "ascii")
    readAsciiBody(path, bytes, h, c, raw);
  else
    readBinaryBody(path, bytes, h, c, raw);
  return raw;
}

}  // namespace rigcal::detail

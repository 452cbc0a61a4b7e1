// PLY reader (own parser; PCL's PLY reader is fragile on malformed input): ascii,
// binary_little_endian and binary_big_endian; reads the `vertex` element's scalar properties and
// skips the other elements (list properties included, e.g. faces or range grids). Every element
// count is checked against the bytes left in the file before anything is allocated.
#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "rigcal/core/error.h"
#include "point_file_internal.h"

namespace rigcal::detail {
namespace {

constexpr std::size_t kMaxHeaderBytes = 64 * 1024;

[[noreturn]] void fail(const std::string& path, const std::string& detail) {
  throw Error(ErrorKind::kData, path, detail);
}

enum class Kind { kInt, kUint, kFloat };
struct ScalarType {
  int size = 0;
  Kind kind = Kind::kInt;
};

bool scalarType(const std::string& name, ScalarType* out) {
  static const struct { const char* name; int size; Kind kind; } kTypes[] = {
      {"char", 1, Kind::kInt},    {"int8", 1, Kind::kInt},      {"uchar", 1, Kind::kUint},
      {"uint8", 1, Kind::kUint},  {"short", 2, Kind::kInt},     {"int16", 2, Kind::kInt},
      {"ushort", 2, Kind::kUint}, {"uint16", 2, Kind::kUint},   {"int", 4, Kind::kInt},
      {"int32", 4, Kind::kInt},   {"uint", 4, Kind::kUint},     {"uint32", 4, Kind::kUint},
      {"float", 4, Kind::kFloat}, {"float32", 4, Kind::kFloat}, {"double", 8, Kind::kFloat},
      {"float64", 8, Kind::kFloat}};
  for (const auto& t : kTypes)
    if (name == t.name) {
      *out = {t.size, t.kind};
      return true;
    }
  return false;
}

struct Property {
  std::string name;
  ScalarType type;
  bool is_list = false;
  ScalarType count_type;
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> props;
  bool fixedSize() const {
    return std::none_of(props.begin(), props.end(), [](const Property& p) { return p.is_list; });
  }
  std::size_t size() const {
    std::size_t s = 0;
    for (const auto& p : props) s += p.type.size;
    return s;
  }
};

struct PlyHeader {
  std::string format;  // ascii | binary_little_endian | binary_big_endian
  std::vector<Element> elements;
  std::size_t data_offset = 0;
};

std::vector<std::string> tokens(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  for (std::string t; in >> t;) out.push_back(t);
  return out;
}

PlyHeader parseHeader(const std::string& path, const std::string& bytes) {
  PlyHeader h;
  std::size_t pos = 0;
  int line_no = 0;
  bool ended = false;
  while (pos < bytes.size() && pos < kMaxHeaderBytes) {
    std::size_t end = bytes.find('\n', pos);
    if (end == std::string::npos) end = bytes.size();
    std::string line = bytes.substr(pos, end - pos);
    pos = std::min(end + 1, bytes.size());
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string where = "header line " + std::to_string(line_no) + ": ";
    if (line_no == 1) {
      if (line != "ply") fail(path, "not a PLY file: the first line is not 'ply'");
      continue;
    }
    const auto t = tokens(line);
    if (t.empty()) continue;
    if (t[0] == "comment" || t[0] == "obj_info") continue;
    if (t[0] == "format") {
      if (t.size() != 3 || (t[1] != "ascii" && t[1] != "binary_little_endian" && t[1] != "binary_big_endian"))
        fail(path, where + "format expects ascii, binary_little_endian or binary_big_endian and a version");
      h.format = t[1];
    } else if (t[0] == "element") {
      if (t.size() != 3 || t[2].find_first_not_of("0123456789") != std::string::npos || t[2].size() > 18)
        fail(path, where + "element expects a name and a non-negative count, found '" + line.substr(0, 80) + "'");
      Element e;
      e.name = t[1];
      e.count = std::stoull(t[2]);
      h.elements.push_back(e);
    } else if (t[0] == "property") {
      if (h.elements.empty()) fail(path, where + "property before any element");
      Property p;
      if (t.size() == 5 && t[1] == "list") {
        p.is_list = true;
        if (!scalarType(t[2], &p.count_type) || p.count_type.kind == Kind::kFloat)
          fail(path, where + "list count type expects an integer type, found '" + t[2] + "'");
        if (!scalarType(t[3], &p.type)) fail(path, where + "unknown property type '" + t[3] + "'");
        p.name = t[4];
      } else if (t.size() == 3) {
        if (!scalarType(t[1], &p.type)) fail(path, where + "unknown property type '" + t[1] + "'");
        p.name = t[2];
      } else {
        fail(path, where + "property expects '<type> <name>' or 'list <count type> <type> <name>'");
      }
      h.elements.back().props.push_back(p);
    } else if (t[0] == "end_header") {
      ended = true;
      break;
    } else {
      fail(path, where + "unknown PLY header keyword '" + t[0].substr(0, 40) + "'");
    }
  }
  if (!ended) fail(path, "no end_header within the first 64 KiB: corrupted PLY header");
  if (h.format.empty()) fail(path, "PLY header has no format line");
  h.data_offset = pos;
  return h;
}

// Binary scalar at p, byte-swapped when the file's endianness differs from this machine's.
double readScalar(const char* p, const ScalarType& type, bool swap) {
  unsigned char b[8];
  std::memcpy(b, p, type.size);
  if (swap) std::reverse(b, b + type.size);
  switch (type.size) {
    case 1: return type.kind == Kind::kInt ? double(static_cast<std::int8_t>(b[0])) : double(b[0]);
    case 2: {
      if (type.kind == Kind::kInt) { std::int16_t v; std::memcpy(&v, b, 2); return v; }
      std::uint16_t v; std::memcpy(&v, b, 2); return v;
    }
    case 4: {
      if (type.kind == Kind::kFloat) { float v; std::memcpy(&v, b, 4); return v; }
      if (type.kind == Kind::kInt) { std::int32_t v; std::memcpy(&v, b, 4); return v; }
      std::uint32_t v; std::memcpy(&v, b, 4); return v;
    }
    default: { double v; std::memcpy(&v, b, 8); return v; }
  }
}

bool littleEndianHost() {
  const std::uint16_t one = 1;
  unsigned char b;
  std::memcpy(&b, &one, 1);
  return b == 1;
}

struct Sink {
  RawCloud* raw;
  FieldChoice c;
  const std::string* path;  // names the file in a bad plane_id error
  void store(std::size_t i, int prop, double v) const {
    if (prop == c.x) raw->x[i] = static_cast<float>(v);
    else if (prop == c.y) raw->y[i] = static_cast<float>(v);
    else if (prop == c.z) raw->z[i] = static_cast<float>(v);
    if (prop == c.intensity) raw->intensity[i] = static_cast<float>(v);
    if (prop == c.time) raw->time[i] = v;
    if (prop == c.label) raw->label[i] = labelFromValue(v, *path, i);
  }
};

void readBinary(const std::string& path, const std::string& bytes, const PlyHeader& h, std::size_t vertex,
                const Sink& sink) {
  const bool swap = (h.format == "binary_little_endian") != littleEndianHost();
  std::size_t pos = h.data_offset;
  auto need = [&](std::uint64_t n, const std::string& what) {
    if (n > bytes.size() - pos)
      fail(path, "truncated: " + what + " needs " + std::to_string(n) + " bytes, the file has " +
                     std::to_string(bytes.size() - pos) + " left");
  };
  for (std::size_t e = 0; e < vertex; ++e) {  // skip the elements before the vertices
    const Element& el = h.elements[e];
    if (el.fixedSize()) {
      if (el.size() > 0 && el.count > (bytes.size() - pos) / el.size())
        need(el.count * el.size(), "element '" + el.name + "' (" + std::to_string(el.count) + " items)");
      pos += el.count * el.size();
      continue;
    }
    for (std::uint64_t i = 0; i < el.count; ++i)
      for (const auto& p : el.props) {
        if (!p.is_list) {
          need(p.type.size, "element '" + el.name + "'");
          pos += p.type.size;
          continue;
        }
        need(p.count_type.size, "element '" + el.name + "'");
        const double n = readScalar(bytes.data() + pos, p.count_type, swap);
        pos += p.count_type.size;
        if (n < 0) fail(path, "element '" + el.name + "': negative list length");
        need(static_cast<std::uint64_t>(n) * p.type.size, "element '" + el.name + "' list");
        pos += static_cast<std::size_t>(n) * p.type.size;
      }
  }
  const Element& v = h.elements[vertex];
  const std::size_t step = v.size();
  if (v.count > (bytes.size() - pos) / std::max<std::size_t>(step, 1))
    fail(path, "truncated: header says " + std::to_string(v.count) + " vertices of " + std::to_string(step) +
                   " bytes = " + std::to_string(v.count * step) + " bytes, the file has " +
                   std::to_string(bytes.size() - pos) + " left");
  std::vector<std::size_t> offset(v.props.size());
  for (std::size_t k = 1; k < v.props.size(); ++k) offset[k] = offset[k - 1] + v.props[k - 1].type.size;
  for (std::size_t i = 0; i < v.count; ++i) {
    const char* row = bytes.data() + pos + i * step;
    for (std::size_t k = 0; k < v.props.size(); ++k)
      sink.store(i, static_cast<int>(k), readScalar(row + offset[k], v.props[k].type, swap));
  }
}

void readAscii(const std::string& path, const std::string& bytes, const PlyHeader& h, std::size_t vertex,
               const Sink& sink) {
  std::size_t pos = h.data_offset;
  int line_no = static_cast<int>(std::count(bytes.begin(), bytes.begin() + h.data_offset, '\n'));
  // The next non-empty line, or false at the end of the file.
  auto next = [&](std::string* line) {
    while (pos < bytes.size()) {
      std::size_t end = bytes.find('\n', pos);
      if (end == std::string::npos) end = bytes.size();
      *line = bytes.substr(pos, end - pos);
      pos = end + 1;
      ++line_no;
      if (line->find_first_not_of(" \t\r") != std::string::npos) return true;
    }
    return false;
  };
  std::string line;
  for (std::size_t e = 0; e < vertex; ++e)
    for (std::uint64_t i = 0; i < h.elements[e].count; ++i)
      if (!next(&line))
        fail(path, "truncated: element '" + h.elements[e].name + "' ends after " + std::to_string(i) + " of " +
                       std::to_string(h.elements[e].count) + " lines");
  const Element& v = h.elements[vertex];
  const std::size_t nprops = v.props.size();
  if (v.count > 0 && v.count * nprops * 2 - 1 > bytes.size() - std::min(pos, bytes.size()))
    fail(path, "truncated: header says " + std::to_string(v.count) + " vertices of " + std::to_string(nprops) +
                   " values, the ascii body has only " + std::to_string(bytes.size() - pos) + " bytes");
  for (std::size_t i = 0; i < v.count; ++i) {
    if (!next(&line))
      fail(path, "truncated: header says " + std::to_string(v.count) + " vertices, the file has " +
                     std::to_string(i));
    const char* q = line.c_str();
    for (std::size_t k = 0; k < nprops; ++k) {
      char* after = nullptr;
      const double value = std::strtod(q, &after);
      if (after == q)
        fail(path, "line " + std::to_string(line_no) + ": expected " + std::to_string(nprops) +
                       " numbers, found " + std::to_string(k));
      q = after;
      sink.store(i, static_cast<int>(k), value);
    }
    while (*q == ' ' || *q == '\t' || *q == '\r') ++q;
    if (*q != '\0')
      fail(path, "line " + std::to_string(line_no) + ": expected " + std::to_string(nprops) +
                     " numbers, found more");
  }
}

}  // namespace

RawCloud readPly(const std::string& path, const ReadOptions& options) {
  return readPlyBytes(path, readWholeFile(path), options);
}

RawCloud readPlyBytes(const std::string& path, const std::string& bytes, const ReadOptions& options) {
  const PlyHeader h = parseHeader(path, bytes);
  std::size_t vertex = h.elements.size();
  for (std::size_t e = 0; e < h.elements.size(); ++e)
    if (h.elements[e].name == "vertex") vertex = e;
  if (vertex == h.elements.size()) fail(path, "PLY header has no 'vertex' element");
  const Element& v = h.elements[vertex];
  if (v.count > options.max_points)
    fail(path, "header says " + std::to_string(v.count) + " vertices, above the limit of " +
                   std::to_string(options.max_points));
  RawCloud raw;
  raw.format = "ply-" + h.format;
  for (const auto& p : v.props) {
    if (p.is_list) fail(path, "vertex property '" + p.name + "' is a list: expected scalar vertex properties");
    raw.fields.push_back(p.name);
  }
  const FieldChoice c = chooseFields(raw.fields, options, path);
  if (c.label >= 0 && v.props[c.label].type.kind == Kind::kFloat)
    fail(path, "vertex property '" + v.props[c.label].name + "' expects an integer type, found a float type");
  if (c.time >= 0) raw.time_field = raw.fields[c.time];
  // Necessary bound before allocating: the vertices alone must fit in the bytes after the header.
  const std::size_t body = bytes.size() - h.data_offset;
  const std::size_t min_bytes = h.format == "ascii" ? 2 * v.props.size() : v.size();
  if (v.count > 0 && v.count > (body + 1) / std::max<std::size_t>(min_bytes, 1))
    fail(path, "truncated: header says " + std::to_string(v.count) + " vertices, the body of " +
                   std::to_string(body) + " bytes cannot hold them");
  raw.n = v.count;
  raw.x.resize(raw.n);
  raw.y.resize(raw.n);
  raw.z.resize(raw.n);
  if (c.intensity >= 0) raw.intensity.resize(raw.n);
  if (c.time >= 0) raw.time.resize(raw.n);
  if (c.label >= 0) raw.label.resize(raw.n);
  const Sink sink{&raw, c, &path};
  if (h.format == "ascii")
    readAscii(path, bytes, h, vertex, sink);
  else
    readBinary(path, bytes, h, vertex, sink);
  return raw;
}

}  // namespace rigcal::detail

// The MapReader behind the config loader (config.cpp) and its calibrate sections
// (config_sections.cpp); private to rigcal::io. A MapReader knows its key path, marks the keys it
// reads and rejects the rest, so an unknown key or a wrong type is always an error naming file,
// line and key.
#pragma once

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "rigcal/core/error.h"
#include "rigcal/io/config.h"

namespace rigcal::config_detail {

inline std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> d(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) d[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = d[0];
    d[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = d[j];
      d[j] = std::min({d[j] + 1, d[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return d[b.size()];
}

inline std::string describe(const YAML::Node& n) {
  if (n.IsNull()) return "nothing";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a map";
  return "'" + n.Scalar() + "'";
}

class MapReader {
 public:
  MapReader(const YAML::Node& node, std::string path, const std::string& file)
      : node_(node), path_(std::move(path)), file_(file) {
    if (!node_.IsMap() && !node_.IsNull()) fail(node_, "expected a map, found " + describe(node_));
    std::set<std::string> seen;
    if (node_.IsMap())
      for (const auto& kv : node_)
        if (!seen.insert(kv.first.Scalar()).second) fail(kv.first, "duplicate key", kv.first.Scalar());
  }

  [[noreturn]] void fail(const YAML::Node& at, const std::string& what, const std::string& key = "") const {
    const std::string full = key.empty() ? path_ : (path_.empty() ? key : path_ + "." + key);
    const int line = at.Mark().line >= 0 ? at.Mark().line + 1 : 0;
    throw Error(ErrorKind::kConfig, file_ + ":" + std::to_string(line) + ": " + (full.empty() ? "" : full + ": ") + what);
  }

  bool has(const std::string& key) const { return node_.IsMap() && static_cast<bool>(constNode()[key]); }
  std::string keyPath(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  const std::string& file() const { return file_; }

  YAML::Node take(const std::string& key) {
    used_.insert(key);
    return node_.IsMap() ? constNode()[key] : YAML::Node();
  }
  YAML::Node require(const std::string& key) {
    if (!has(key)) {
      // A misspelt required key is reported as what it is, with the key it should be.
      if (node_.IsMap())
        for (const auto& kv : node_) {
          const std::string k = kv.first.Scalar();
          if (!known_.count(k) && editDistance(k, key) < 3)
            fail(kv.first, "unknown key (did you mean '" + key + "'?)", k);
        }
      fail(node_, "required key '" + key + "' is missing");
    }
    return take(key);
  }

  void number(const std::string& key, double& out, double lo = -HUGE_VAL, double hi = HUGE_VAL, bool open_lo = false) {
    if (!has(key)) return;
    const YAML::Node n = take(key);
    out = asNumber(n, key);
    if (out < lo || out > hi || (open_lo && out == lo)) {
      std::ostringstream range;
      range << (open_lo ? "(" : "[") << lo << ", " << hi << "]";
      fail(n, "expected a value in " + range.str() + ", found " + n.Scalar(), key);
    }
  }
  void integer(const std::string& key, long long& out, long long lo, long long hi) {
    if (!has(key)) return;
    const YAML::Node n = take(key);
    long long v = 0;
    if (!n.IsScalar() || !YAML::convert<long long>::decode(n, v)) fail(n, "expected an integer, found " + describe(n), key);
    if (v < lo || v > hi)
      fail(n, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], found " + n.Scalar(), key);
    out = v;
  }
  void boolean(const std::string& key, bool& out) {
    if (!has(key)) return;
    const YAML::Node n = take(key);
    bool v = false;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) fail(n, "expected true or false, found " + describe(n), key);
    out = v;
  }
  void text(const std::string& key, std::string& out) {
    if (!has(key)) return;
    const YAML::Node n = take(key);
    if (!n.IsScalar()) fail(n, "expected a string, found " + describe(n), key);
    out = n.Scalar();
  }
  Vec3 vec3(const YAML::Node& n, const std::string& key) const {
    if (!n.IsSequence() || n.size() != 3) fail(n, "expected a list of 3 numbers, found " + describe(n), key);
    return Vec3(asNumber(n[0], key), asNumber(n[1], key), asNumber(n[2], key));
  }
  double asNumber(const YAML::Node& n, const std::string& key) const {
    double v = 0.0;
    if (!n.IsScalar() || n.Tag() == "!" || !YAML::convert<double>::decode(n, v) || !std::isfinite(v))
      fail(n, "expected a number, found " + describe(n), key);
    return v;
  }

  /// Unknown keys are errors (with the nearest known key as a hint).
  void finish() const {
    if (!node_.IsMap()) return;
    for (const auto& kv : node_) {
      const std::string key = kv.first.as<std::string>();
      if (used_.count(key)) continue;
      std::string hint;
      std::size_t best = 3;
      for (const auto& u : known_)
        if (const std::size_t d = editDistance(key, u); d < best) best = d, hint = " (did you mean '" + u + "'?)";
      // A key written without its unit suffix or cut short (`max_stddev_rotation`, `plane_thresh`).
      if (hint.empty())
        for (const auto& u : known_)
          if (u.size() > key.size() && u.compare(0, key.size(), key) == 0) {
            hint = " (did you mean '" + u + "'?)";
            break;
          }
      fail(kv.first, "unknown key" + hint, key);
    }
  }
  /// Declares the keys of this section (for the unknown-key hint).
  void known(std::initializer_list<const char*> keys) { known_.insert(keys.begin(), keys.end()); }

  const YAML::Node& node() const { return node_; }
  /// Lookup without yaml-cpp's non-const operator[] (which may insert).
  const YAML::Node& constNode() const { return node_; }
  const std::string& path() const { return path_; }

 private:
  YAML::Node node_;
  std::string path_;
  std::string file_;
  std::set<std::string> used_;
  std::set<std::string> known_;
};

/// A number as dumpConfig writes it (%.10g).
inline std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

// Reading helpers for any section.

inline void integerField(MapReader& r, const std::string& key, int& out, long long lo, long long hi) {
  long long v = out;
  r.integer(key, v, lo, hi);
  out = static_cast<int>(v);
}
inline void sizeField(MapReader& r, const std::string& key, std::size_t& out, long long lo, long long hi) {
  long long v = static_cast<long long>(out);
  r.integer(key, v, lo, hi);
  out = static_cast<std::size_t>(v);
}

template <typename E>
using Names = std::vector<std::pair<const char*, E>>;

/// "a, b or c"
template <typename E>
std::string alternatives(const Names<E>& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i)
    s += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + std::string(names[i].first);
  return s;
}

template <typename E>
E choiceOf(const MapReader& r, const YAML::Node& n, const std::string& key, const Names<E>& names) {
  if (n.IsScalar())
    for (const auto& [name, value] : names)
      if (n.Scalar() == name) return value;
  r.fail(n, "expected " + alternatives(names) + ", found " + describe(n), key);
}

template <typename E>
void choice(MapReader& r, const std::string& key, E& out, const Names<E>& names) {
  if (r.has(key)) out = choiceOf(r, r.take(key), key, names);
}

template <typename E>
const char* nameOf(E value, const Names<E>& names) {
  for (const auto& [name, v] : names)
    if (v == value) return name;
  return "unknown";
}

/// A list under `key` (absent: `out` unchanged); each item through `item(node, path)`.
template <typename T, typename F>
void list(MapReader& r, const std::string& key, std::vector<T>& out, F item) {
  if (!r.has(key)) return;
  const YAML::Node n = r.take(key);
  if (!n.IsSequence()) r.fail(n, "expected a list, found " + describe(n), key);
  std::vector<T> v;
  for (std::size_t i = 0; i < n.size(); ++i) v.push_back(item(n[i], key + "[" + std::to_string(i) + "]"));
  out = std::move(v);
}

/// The node of a dotted field path under `n` ("hand_eye.max_pairs"), or the deepest that exists.
/// (Never assigns a YAML::Node: that would rebind the tree's node.)
inline YAML::Node fieldNode(const YAML::Node& n, const std::string& field) {
  if (!n.IsMap() || field.empty()) return n;
  const std::size_t dot = std::min(field.find('.'), field.size());
  const YAML::Node child = n[field.substr(0, dot)];
  if (!child || child.Mark().line < 0) return n;
  return dot < field.size() ? fieldNode(child, field.substr(dot + 1)) : child;
}

/// Binds the sub-map `key` of r into `s` and then checks s.isValid: a failure is a config error
/// at that section ("<file>:<line>: <section>: <field> must be ...").
template <typename S, typename Bind>
void section(MapReader& r, const std::string& key, S& s, Bind bind) {
  if (!r.has(key)) return;
  const YAML::Node n = r.take(key);
  MapReader sr(n, r.keyPath(key), r.file());
  bind(sr, s);
  sr.finish();
  std::string why;
  if (s.isValid(&why)) return;
  // The line of the field the message names ("a.b must be ..."), when the file writes it.
  sr.fail(fieldNode(n, why.substr(0, why.find(' '))), why);
}

// Angles the struct keeps in radians are degrees in the config: v * M_PI / 180 in the order the
// struct default is written, so 0.1 deg reads as exactly the default 0.1 * M_PI / 180.0.
inline double radiansOf(double deg) { return deg * M_PI / 180.0; }
inline double degreesOf(double rad) { return rad * 180.0 / M_PI; }

/// Reads the sections solver, association, initial_guess, trajectory, covariance, uncertainty and check of the root
/// map into c (each absent section keeps its struct defaults), each checked by its isValid.
void bindCalibrateSections(MapReader& root, Config& c);

/// Writes those sections, every key, for dumpConfig.
void dumpCalibrateSections(std::ostringstream& o, const Config& c);

}  // namespace rigcal::config_detail

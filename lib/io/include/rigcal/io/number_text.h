// Numbers as text for rigcal's output files: the shortest decimal that reads back to the same double
// (so a write -> read round trip is exact), and YAML/JSON-safe string quoting. Plain std only.
#pragma once

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>

namespace rigcal::io {

/// Shortest round-trip decimal of v ("0.1", "1e-07", "-3"); YAML's ".nan", ".inf", "-.inf" for the
/// non-finite values.
inline std::string numberText(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  if (v == 0.0) return "0";  // also -0
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

/// v with `decimals` digits after the point, for human-facing text ("nan"/"inf" kept readable).
inline std::string fixedText(double v, int decimals) {
  if (!std::isfinite(v)) return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s(buf);
  if (s.find_first_not_of("-0.") == std::string::npos && s[0] == '-') s.erase(0, 1);  // no "-0.00"
  return s;
}

/// A double-quoted string with JSON escapes, valid as a YAML and a JSON scalar.
inline std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

/// A YAML map key or plain scalar: left bare when it is a plain identifier that no YAML parser reads
/// as a number, bool or null; quoted otherwise.
inline std::string yamlKey(const std::string& s) {
  static const char* const kReserved[] = {"true", "false", "yes", "no", "on", "off", "null", "y", "n", "~"};
  bool plain = !s.empty() && (std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_');
  for (const char c : s) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) plain = false;
  }
  if (plain) {
    std::string lower;
    for (const char c : s) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    for (const char* r : kReserved) {
      if (lower == r) plain = false;
    }
  }
  return plain ? s : quoted(s);
}

}  // namespace rigcal::io

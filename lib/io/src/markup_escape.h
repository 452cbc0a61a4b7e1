// Escaping text for XML (URDF) and HTML (report.html); private to rigcal::io.
#pragma once

#include <string>

namespace rigcal::io {

/// s with & < > " replaced by their character entities, and ' by &apos; when `apostrophe` (XML
/// attribute values in either quote; the HTML report quotes attributes with " only).
inline std::string escapeMarkup(const std::string& s, bool apostrophe) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'':
        out += apostrophe ? "&apos;" : "'";
        break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace rigcal::io

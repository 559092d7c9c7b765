#include "text.hpp"

#include <cmath>
#include <cstdio>

namespace waco::runner::report {

std::string Esc(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      case '\'': o += "&#39;"; break;
      default: o += c;
    }
  }
  return o;
}

std::string Fmt(double v, int decimals) {
  if (!std::isfinite(v)) return "&#8212;";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s = buf;
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

std::string FmtAuto(double v) {
  if (!std::isfinite(v)) return "&#8212;";
  if (std::abs(v - std::round(v)) < 1e-9 && std::abs(v) < 1e12) return Fmt(std::round(v), 0);
  if (std::abs(v) >= 1000) return Fmt(v, 0);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

}  // namespace waco::runner::report

#include "waco/runner/report.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "waco/common/io.hpp"

namespace waco::runner {

using nlohmann::json;

const std::vector<PaperLocation>& PaperTableI() {
  // Table I and the discussion of Section IV-C (reference distances).
  static const std::vector<PaperLocation> rows = {
      {"A", 1.7, 7.0, 3.3}, {"B", 11.5, 32.9, 3.8}, {"C", 4.0, 26.1, 5.9}};
  return rows;
}

namespace {

// ---------------------------------------------------------------------------
// Reading results.json: absent or null is "not in this run"; a wrong type is an
// error naming the field.

struct FieldError : std::runtime_error {
  FieldError(const std::string& field, const std::string& what) : std::runtime_error(what), field(field) {}
  std::string field;
};

std::string Join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }
std::string Index(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

const json* Get(const json& obj, const std::string& key) {
  if (!obj.is_object()) return nullptr;
  const auto it = obj.find(key);
  return it == obj.end() || it->is_null() ? nullptr : &*it;
}

[[noreturn]] void Wrong(const std::string& field, const char* expected, const json& got) {
  throw FieldError(field, std::string("expected ") + expected + ", got " + got.type_name() + " " + got.dump().substr(0, 40));
}

std::optional<double> Num(const json& obj, const std::string& key, const std::string& path) {
  const json* v = Get(obj, key);
  if (!v) return std::nullopt;
  if (!v->is_number()) Wrong(Join(path, key), "a number or null", *v);
  return v->get<double>();
}

std::optional<std::string> Str(const json& obj, const std::string& key, const std::string& path) {
  const json* v = Get(obj, key);
  if (!v) return std::nullopt;
  if (v->is_string()) return v->get<std::string>();
  if (v->is_number() || v->is_boolean()) return v->dump();
  Wrong(Join(path, key), "a string", *v);
}

const json* Arr(const json& obj, const std::string& key, const std::string& path) {
  const json* v = Get(obj, key);
  if (v && !v->is_array()) Wrong(Join(path, key), "an array", *v);
  return v;
}

const json* Obj(const json& obj, const std::string& key, const std::string& path) {
  const json* v = Get(obj, key);
  if (v && !v->is_object()) Wrong(Join(path, key), "an object", *v);
  return v;
}

void RequireObject(const json& v, const std::string& path) {
  if (!v.is_object()) Wrong(path, "an object", v);
}

// A point [x, y, ...] of at least two numbers.
std::optional<std::pair<double, double>> Xy(const json& v, const std::string& path) {
  if (v.is_null()) return std::nullopt;
  if (!v.is_array() || v.size() < 2 || !v[0].is_number() || !v[1].is_number())
    Wrong(path, "an array of at least two numbers", v);
  return std::make_pair(v[0].get<double>(), v[1].get<double>());
}

// ---------------------------------------------------------------------------
// Text.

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

// Compact number for tables: integers as such, else about four significant digits.
std::string FmtAuto(double v) {
  if (!std::isfinite(v)) return "&#8212;";
  if (std::abs(v - std::round(v)) < 1e-9 && std::abs(v) < 1e12) return Fmt(std::round(v), 0);
  if (std::abs(v) >= 1000) return Fmt(v, 0);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// SVG coordinates: one decimal.
std::string P(double v) { return Fmt(v, 1); }

const char* const kNa = "<span class=\"na\">not in this run</span>";

std::string NaOr(const std::optional<double>& v, int decimals, const std::string& unit = "") {
  return v ? Fmt(*v, decimals) + unit : std::string(kNa);
}

const char* kPalette[] = {"#2563eb", "#ea580c", "#16a34a", "#9333ea", "#db2777", "#0891b2", "#ca8a04", "#4b5563"};
std::string Colour(std::size_t i) { return kPalette[i % (sizeof kPalette / sizeof kPalette[0])]; }

// Status words: pass, warn or fail colour.
std::string StatusClass(const std::string& s) {
  static const std::set<std::string> good = {"ok", "done", "converged", "reached", "true", "passed"};
  static const std::set<std::string> neutral = {"pending", "active", "skipped", "running"};
  static const std::set<std::string> warn = {"incomplete", "dots_missing", "tasks_failed", "degraded"};
  if (good.count(s)) return "ok";
  if (neutral.count(s)) return "neutral";
  if (warn.count(s)) return "warn";
  return "bad";
}

std::string Badge(const std::string& s) { return "<span class=\"badge " + StatusClass(s) + "\">" + Esc(s) + "</span>"; }

// ---------------------------------------------------------------------------
// Base64 for the embedded pictures.

std::string Base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned n = (unsigned char)in[i] << 16 | (unsigned char)in[i + 1] << 8 | (unsigned char)in[i + 2];
    out += t[n >> 18 & 63];
    out += t[n >> 12 & 63];
    out += t[n >> 6 & 63];
    out += t[n & 63];
  }
  if (i + 1 == in.size()) {
    const unsigned n = (unsigned char)in[i] << 16;
    out += t[n >> 18 & 63];
    out += t[n >> 12 & 63];
    out += "==";
  } else if (i + 2 == in.size()) {
    const unsigned n = (unsigned char)in[i] << 16 | (unsigned char)in[i + 1] << 8;
    out += t[n >> 18 & 63];
    out += t[n >> 12 & 63];
    out += t[n >> 6 & 63];
    out += '=';
  }
  return out;
}

std::optional<std::string> ReadBinary(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string MimeOf(const std::string& file) {
  std::string ext = std::filesystem::path(file).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".jpg" || ext == ".jpeg") return "image/jpeg";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".gif") return "image/gif";
  return "image/png";
}

// ---------------------------------------------------------------------------
// Plot scaffolding: an axis maps data to pixels, linear or log10.

struct Axis {
  double lo = 0, hi = 1, p0 = 0, p1 = 1;
  bool log = false;
  double Map(double v) const {
    if (log) {
      v = std::max(v, lo);
      return p0 + (std::log10(v) - std::log10(lo)) / (std::log10(hi) - std::log10(lo)) * (p1 - p0);
    }
    return p0 + (v - lo) / (hi - lo) * (p1 - p0);
  }
};

double NiceStep(double range, int n) {
  const double raw = range / std::max(1, n);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  return (f <= 1 ? 1 : f <= 2 ? 2 : f <= 2.5 ? 2.5 : f <= 5 ? 5 : 10) * mag;
}

std::vector<double> Ticks(const Axis& a, int n = 5) {
  std::vector<double> t;
  if (a.log) {
    for (double d = a.lo; d <= a.hi * 1.0001; d *= 10) t.push_back(d);
    if (t.size() < 3) {
      std::vector<double> more;
      for (double d : t)
        for (double m : {1.0, 2.0, 5.0})
          if (d * m <= a.hi * 1.0001) more.push_back(d * m);
      t = more;
    }
    return t;
  }
  const double step = NiceStep(a.hi - a.lo, n);
  for (double v = std::ceil(a.lo / step - 1e-9) * step; v <= a.hi + step * 1e-6; v += step)
    t.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
  return t;
}

std::string TickLabel(double v) {
  const double a = std::abs(v);
  if (a == 0) return "0";
  if (a >= 10 || std::abs(v - std::round(v)) < 1e-9) return Fmt(v, 0);
  if (a >= 1 || std::abs(v * 10 - std::round(v * 10)) < 1e-6) return Fmt(v, 1);
  return Fmt(v, a >= 0.01 ? 2 : 3);
}

// A value axis over [0, max] (linear) or decades (log) when the data span more
// than ~50x, as the twin's errors may (1 mm at A, hundreds of mm elsewhere).
Axis ValueAxis(const std::vector<double>& values, double p0, double p1) {
  Axis a;
  a.p0 = p0;
  a.p1 = p1;
  double mx = 0, mn_pos = 1e300;
  for (double v : values) {
    mx = std::max(mx, v);
    if (v > 0) mn_pos = std::min(mn_pos, v);
  }
  if (mx <= 0) mx = 1;
  if (mn_pos < 1e300 && mx / mn_pos > 50) {
    a.log = true;
    a.lo = std::pow(10.0, std::floor(std::log10(mn_pos)));
    a.hi = std::pow(10.0, std::ceil(std::log10(mx * 1.05)));
  } else {
    a.lo = 0;
    const double step = NiceStep(mx * 1.08, 5);
    a.hi = std::ceil(mx * 1.08 / step) * step;
  }
  return a;
}

std::string SvgOpen(double w, double h, const std::string& title) {
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 " << P(w) << " " << P(h) << "\" width=\"" << P(w)
    << "\" height=\"" << P(h) << "\" role=\"img\" aria-label=\"" << Esc(title) << "\"><title>" << Esc(title)
    << "</title>";
  return s.str();
}

// Horizontal grid lines and labels of a y axis, framed plot area.
void YGrid(std::ostringstream& s, const Axis& y, double x0, double x1, const std::string& label) {
  for (double t : Ticks(y)) {
    const double py = y.Map(t);
    s << "<line class=\"grid\" x1=\"" << P(x0) << "\" x2=\"" << P(x1) << "\" y1=\"" << P(py) << "\" y2=\"" << P(py)
      << "\"/><text class=\"tick\" x=\"" << P(x0 - 5) << "\" y=\"" << P(py + 3.5) << "\" text-anchor=\"end\">"
      << TickLabel(t) << "</text>";
  }
  const double mid = (y.p0 + y.p1) / 2;
  s << "<text class=\"axl\" transform=\"translate(" << P(x0 - 38) << "," << P(mid) << ") rotate(-90)\" text-anchor=\"middle\">"
    << Esc(label) << (y.log ? " (log)" : "") << "</text>";
}

void XGrid(std::ostringstream& s, const Axis& x, double y0, double y1, const std::string& label) {
  for (double t : Ticks(x)) {
    const double px = x.Map(t);
    s << "<line class=\"grid\" x1=\"" << P(px) << "\" x2=\"" << P(px) << "\" y1=\"" << P(y0) << "\" y2=\"" << P(y1)
      << "\"/><text class=\"tick\" x=\"" << P(px) << "\" y=\"" << P(y0 + 14) << "\" text-anchor=\"middle\">"
      << TickLabel(t) << "</text>";
  }
  s << "<text class=\"axl\" x=\"" << P((x.p0 + x.p1) / 2) << "\" y=\"" << P(y0 + 30) << "\" text-anchor=\"middle\">"
    << Esc(label) << "</text>";
}

void Frame(std::ostringstream& s, double x0, double y0, double x1, double y1) {
  s << "<rect class=\"frame\" x=\"" << P(x0) << "\" y=\"" << P(y0) << "\" width=\"" << P(x1 - x0) << "\" height=\""
    << P(y1 - y0) << "\"/>";
}

double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(pos));
  const double f = pos - i;
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / v.size();
}

// ---------------------------------------------------------------------------
// The data of the report, gathered from results.json.

struct Dot {
  std::string id, group, location, failure;
  std::optional<double> abs_mm, lat_mm, vert_mm, normal_mm;
  std::optional<std::pair<double, double>> commanded_xy;
  bool ok = false;
  bool placed() const { return ok && abs_mm.has_value(); }
};

struct LocationStats {
  std::string location;
  std::optional<double> ref_m, mean_abs_mm, mean_rel_mm;
  int dots = 0;
  std::vector<double> abs_mm, rel_mm;              // per dot and per dot pair
  std::vector<std::pair<double, double>> lat_vert;  // per dot
};

struct Group {
  std::string name;
  std::vector<LocationStats> locations;  // sorted by name
  std::optional<bool> grows;
  LocationStats& At(const std::string& loc) {
    for (auto& l : locations)
      if (l.location == loc) return l;
    locations.push_back(LocationStats{});
    locations.back().location = loc;
    return locations.back();
  }
};

const PaperLocation* Paper(const std::string& location) {
  for (const auto& p : PaperTableI())
    if (location == p.location) return &p;
  return nullptr;
}

std::vector<Dot> ReadDots(const json& r) {
  std::vector<Dot> dots;
  const json* tasks = Arr(r, "tasks", "");
  if (!tasks) return dots;
  for (std::size_t i = 0; i < tasks->size(); ++i) {
    const std::string p = Index("tasks", i);
    const json& t = (*tasks)[i];
    RequireObject(t, p);
    Dot d;
    d.id = Str(t, "id", p).value_or(std::to_string(i));
    d.group = Str(t, "group", p).value_or("");
    d.location = Str(t, "location", p).value_or("");
    d.failure = Str(t, "failure", p).value_or("");
    d.abs_mm = Num(t, "abs_error_mm", p);
    d.lat_mm = Num(t, "lateral_error_mm", p);
    d.vert_mm = Num(t, "vertical_error_mm", p);
    d.normal_mm = Num(t, "normal_error_mm", p);
    if (const json* c = Get(t, "commanded_xyz_m")) d.commanded_xy = Xy(*c, Join(p, "commanded_xyz_m"));
    if (const json* e = Get(t, "executed_xyz_m")) Xy(*e, Join(p, "executed_xyz_m"));
    if (const json* ok = Get(t, "ok")) {
      if (!ok->is_boolean()) Wrong(Join(p, "ok"), "a boolean", *ok);
      d.ok = ok->get<bool>();
    } else {
      d.ok = d.abs_mm.has_value();
    }
    dots.push_back(d);
  }
  return dots;
}

std::vector<Group> ReadGroups(const json& r, const std::vector<Dot>& dots) {
  std::vector<Group> groups;
  auto at = [&](const std::string& name) -> Group& {
    for (auto& g : groups)
      if (g.name == name) return g;
    groups.push_back(Group{name, {}, std::nullopt});
    return groups.back();
  };
  // Distributions from the dots (group order as the run placed them).
  std::map<std::pair<std::string, std::string>, std::vector<std::pair<double, double>>> errs;
  for (const Dot& d : dots) {
    LocationStats& l = at(d.group).At(d.location);
    if (!d.placed()) continue;
    l.abs_mm.push_back(*d.abs_mm);
    if (d.lat_mm && d.vert_mm) {
      l.lat_vert.push_back({*d.lat_mm, *d.vert_mm});
      errs[{d.group, d.location}].push_back({*d.lat_mm, *d.vert_mm});
    }
  }
  for (auto& [key, e] : errs) {
    LocationStats& l = at(key.first).At(key.second);
    for (std::size_t i = 0; i < e.size(); ++i)
      for (std::size_t j = i + 1; j < e.size(); ++j)
        l.rel_mm.push_back(std::hypot(e[i].first - e[j].first, e[i].second - e[j].second));
  }
  // Table I figures as the run summarised them.
  bool have_summary = false;
  if (const json* summary = Arr(r, "summary", "")) {
    for (std::size_t i = 0; i < summary->size(); ++i) {
      const std::string p = Index("summary", i);
      const json& row = (*summary)[i];
      RequireObject(row, p);
      LocationStats& l = at(Str(row, "group", p).value_or("")).At(Str(row, "location", p).value_or(""));
      l.ref_m = Num(row, "lateral_reference_distance_m", p);
      l.mean_abs_mm = Num(row, "mean_abs_error_mm", p);
      l.mean_rel_mm = Num(row, "mean_rel_error_mm", p);
      l.dots = static_cast<int>(Num(row, "dots", p).value_or(0));
      have_summary = true;
    }
  }
  if (!have_summary) {  // an older results file: the same means from the dots
    for (auto& g : groups)
      for (auto& l : g.locations) {
        l.dots = static_cast<int>(l.abs_mm.size());
        if (!l.abs_mm.empty()) l.mean_abs_mm = Mean(l.abs_mm);
        if (!l.rel_mm.empty()) l.mean_rel_mm = Mean(l.rel_mm);
      }
  }
  // Reference distances of dots in runs without a summary.
  if (const json* tasks = Get(r, "tasks"))
    for (std::size_t i = 0; i < tasks->size(); ++i) {
      const json& t = (*tasks)[i];
      if (auto ref = Num(t, "lateral_reference_distance_m", Index("tasks", i))) {
        LocationStats& l = at(Str(t, "group", "").value_or("")).At(Str(t, "location", "").value_or(""));
        if (!l.ref_m) l.ref_m = ref;
      }
    }
  if (const json* by = Obj(r, "summary_by_group", ""))
    for (auto it = by->begin(); it != by->end(); ++it) {
      const std::string p = Join("summary_by_group", it.key());
      RequireObject(it.value(), p);
      if (const json* g = Get(it.value(), "grows_with_distance")) {
        if (!g->is_boolean()) Wrong(Join(p, "grows_with_distance"), "a boolean", *g);
        at(it.key()).grows = g->get<bool>();
      }
    }
  for (auto& g : groups)
    std::sort(g.locations.begin(), g.locations.end(),
              [](const LocationStats& a, const LocationStats& b) { return a.location < b.location; });
  return groups;
}

std::string GroupTitle(const std::string& g) { return g.empty() ? "all dots" : g; }

// ---------------------------------------------------------------------------
// Plots.

struct BoxSeries {
  std::string label;
  std::vector<double> values;
  std::optional<double> paper_mean;
  std::string colour;
};

// Box (quartiles), whiskers (total spread), points, twin mean (diamond) and the
// paper's mean (dashed), per location, as the paper's Fig. "all errors".
std::string BoxPlot(const std::string& title, const std::string& ylabel, const std::vector<BoxSeries>& series) {
  const double l = 56, r = 12, t = 26, b = 40, slot = 82;
  const double w = std::max(250.0, l + r + slot * series.size()), h = 270;
  std::vector<double> all;
  for (const auto& s : series) {
    all.insert(all.end(), s.values.begin(), s.values.end());
    if (s.paper_mean) all.push_back(*s.paper_mean);
  }
  const Axis y = ValueAxis(all, h - b, t);
  std::ostringstream s;
  s << SvgOpen(w, h, title);
  s << "<text class=\"ptitle\" x=\"" << P(l) << "\" y=\"16\">" << Esc(title) << "</text>";
  YGrid(s, y, l, w - r, ylabel);
  const double step = (w - l - r) / std::max<std::size_t>(1, series.size());
  for (std::size_t i = 0; i < series.size(); ++i) {
    const BoxSeries& bs = series[i];
    const double cx = l + step * (i + 0.5), bw = 30;
    s << "<text class=\"tick\" x=\"" << P(cx) << "\" y=\"" << P(h - b + 15) << "\" text-anchor=\"middle\">"
      << Esc(bs.label) << "</text>";
    s << "<text class=\"note\" x=\"" << P(cx) << "\" y=\"" << P(h - b + 28) << "\" text-anchor=\"middle\">n="
      << bs.values.size() << "</text>";
    if (!bs.values.empty()) {
      const double q1 = y.Map(Quantile(bs.values, 0.25)), q3 = y.Map(Quantile(bs.values, 0.75));
      const double med = y.Map(Quantile(bs.values, 0.5));
      const double lo = y.Map(*std::min_element(bs.values.begin(), bs.values.end()));
      const double hi = y.Map(*std::max_element(bs.values.begin(), bs.values.end()));
      s << "<line stroke=\"" << bs.colour << "\" x1=\"" << P(cx) << "\" x2=\"" << P(cx) << "\" y1=\"" << P(lo)
        << "\" y2=\"" << P(hi) << "\"/>";
      for (double e : {lo, hi})
        s << "<line stroke=\"" << bs.colour << "\" x1=\"" << P(cx - 8) << "\" x2=\"" << P(cx + 8) << "\" y1=\"" << P(e)
          << "\" y2=\"" << P(e) << "\"/>";
      s << "<rect x=\"" << P(cx - bw / 2) << "\" y=\"" << P(std::min(q1, q3)) << "\" width=\"" << P(bw)
        << "\" height=\"" << P(std::max(1.0, std::abs(q1 - q3))) << "\" fill=\"" << bs.colour
        << "\" fill-opacity=\".15\" stroke=\"" << bs.colour << "\"/>";
      s << "<line stroke=\"" << bs.colour << "\" stroke-width=\"2\" x1=\"" << P(cx - bw / 2) << "\" x2=\""
        << P(cx + bw / 2) << "\" y1=\"" << P(med) << "\" y2=\"" << P(med) << "\"/>";
      for (std::size_t k = 0; k < bs.values.size(); ++k) {
        const double jitter = (static_cast<double>((k * 7) % 11) - 5.0) * 2.2;
        s << "<circle cx=\"" << P(cx + 24 + jitter * 0.5) << "\" cy=\"" << P(y.Map(bs.values[k]))
          << "\" r=\"2.4\" fill=\"" << bs.colour << "\" fill-opacity=\".7\"/>";
      }
      const double m = y.Map(Mean(bs.values));
      s << "<path d=\"M" << P(cx) << " " << P(m - 5) << "l5 5-5 5-5-5z\" fill=\"#fff\" stroke=\"#0f172a\"/>";
    } else {
      s << "<text class=\"note\" x=\"" << P(cx) << "\" y=\"" << P((t + h - b) / 2) << "\" text-anchor=\"middle\">no dots</text>";
    }
    if (bs.paper_mean) {
      const double py = y.Map(*bs.paper_mean);
      s << "<line class=\"paper\" x1=\"" << P(cx - 26) << "\" x2=\"" << P(cx + 26) << "\" y1=\"" << P(py) << "\" y2=\""
        << P(py) << "\"/>";
    }
  }
  Frame(s, l, t, w - r, h - b);
  s << "</svg>";
  return s.str();
}

// Lateral vs vertical error of each dot at one location, equal scales.
std::string ScatterPanel(const std::string& title, const std::vector<std::pair<double, double>>& pts,
                         const std::string& colour) {
  const double l = 50, r = 10, t = 26, b = 40, side = 170;
  const double w = l + side + r, h = t + side + b;
  double m = 0.5;
  for (const auto& p : pts) m = std::max({m, std::abs(p.first), std::abs(p.second)});
  const double step = NiceStep(2 * m * 1.1, 4);
  const double R = std::ceil(m * 1.1 / step) * step;
  Axis x{-R, R, l, l + side, false}, y{-R, R, t + side, t, false};
  std::ostringstream s;
  s << SvgOpen(w, h, title);
  s << "<text class=\"ptitle\" x=\"" << P(l) << "\" y=\"16\">" << Esc(title) << "</text>";
  YGrid(s, y, l, l + side, "vertical [mm]");
  XGrid(s, x, t + side, t, "lateral [mm]");
  s << "<line class=\"zero\" x1=\"" << P(x.Map(0)) << "\" x2=\"" << P(x.Map(0)) << "\" y1=\"" << P(t) << "\" y2=\""
    << P(t + side) << "\"/><line class=\"zero\" x1=\"" << P(l) << "\" x2=\"" << P(l + side) << "\" y1=\""
    << P(y.Map(0)) << "\" y2=\"" << P(y.Map(0)) << "\"/>";
  double mx = 0, my = 0;
  for (const auto& p : pts) {
    s << "<circle cx=\"" << P(x.Map(p.first)) << "\" cy=\"" << P(y.Map(p.second)) << "\" r=\"3.2\" fill=\"" << colour
      << "\" fill-opacity=\".75\"/>";
    mx += p.first / pts.size();
    my += p.second / pts.size();
  }
  if (pts.empty())
    s << "<text class=\"note\" x=\"" << P(l + side / 2) << "\" y=\"" << P(t + side / 2) << "\" text-anchor=\"middle\">no dots</text>";
  else
    s << "<path d=\"M" << P(x.Map(mx) - 6) << " " << P(y.Map(my)) << "h12M" << P(x.Map(mx)) << " " << P(y.Map(my) - 6)
      << "v12\" stroke=\"#0f172a\" stroke-width=\"1.5\"/>";
  Frame(s, l, t, l + side, t + side);
  s << "</svg>";
  return s.str();
}

// Mean absolute error against the lateral reference distance: the paper's three
// locations beside the twin's, per group.
std::string DistancePlot(const std::vector<Group>& groups) {
  const double l = 60, r = 14, t = 26, b = 42, w = 520, h = 290;
  std::vector<double> ys, xs;
  for (const auto& p : PaperTableI()) {
    ys.push_back(p.mean_abs_error_mm);
    xs.push_back(p.lateral_reference_distance_m);
  }
  for (const auto& g : groups)
    for (const auto& loc : g.locations)
      if (loc.ref_m && loc.mean_abs_mm) {
        ys.push_back(*loc.mean_abs_mm);
        xs.push_back(*loc.ref_m);
      }
  const Axis y = ValueAxis(ys, h - b, t);
  const double xmax = *std::max_element(xs.begin(), xs.end());
  const double xstep = NiceStep(xmax * 1.08, 6);
  const Axis x{0, std::ceil(xmax * 1.08 / xstep) * xstep, l, w - r, false};
  std::ostringstream s;
  s << SvgOpen(w, h, "Mean absolute error against lateral reference distance");
  s << "<text class=\"ptitle\" x=\"" << P(l) << "\" y=\"16\">Mean absolute error vs. lateral reference distance</text>";
  YGrid(s, y, l, w - r, "mean abs. error [mm]");
  XGrid(s, x, h - b, t, "lateral HAL reference distance [m]");
  // Paper: black squares, in distance order.
  std::vector<PaperLocation> paper = PaperTableI();
  std::sort(paper.begin(), paper.end(), [](const PaperLocation& a, const PaperLocation& b) {
    return a.lateral_reference_distance_m < b.lateral_reference_distance_m;
  });
  s << "<polyline class=\"paperline\" points=\"";
  for (const auto& p : paper) s << P(x.Map(p.lateral_reference_distance_m)) << "," << P(y.Map(p.mean_abs_error_mm)) << " ";
  s << "\"/>";
  for (const auto& p : paper) {
    const double px = x.Map(p.lateral_reference_distance_m), py = y.Map(p.mean_abs_error_mm);
    s << "<rect x=\"" << P(px - 4) << "\" y=\"" << P(py - 4) << "\" width=\"8\" height=\"8\" fill=\"#0f172a\"/>";
  }
  // Location names along the top, once per distance.
  std::map<long, std::set<std::string>> names;
  for (const auto& p : paper) names[std::lround(p.lateral_reference_distance_m * 100)].insert(p.location);
  for (const auto& g : groups)
    for (const auto& loc : g.locations)
      if (loc.ref_m && loc.mean_abs_mm) names[std::lround(*loc.ref_m * 100)].insert(loc.location);
  for (const auto& [d, set] : names) {
    std::string label;
    for (const auto& n : set) label += (label.empty() ? "" : ",") + n;
    const double px = x.Map(d / 100.0);
    s << "<line class=\"zero\" x1=\"" << P(px) << "\" x2=\"" << P(px) << "\" y1=\"" << P(t + 16) << "\" y2=\""
      << P(h - b) << "\"/><text class=\"loc\" x=\"" << P(px) << "\" y=\"" << P(t + 13) << "\" text-anchor=\"middle\">"
      << Esc(label) << "</text>";
  }
  for (std::size_t gi = 0; gi < groups.size(); ++gi) {
    std::vector<std::pair<double, const LocationStats*>> pts;
    for (const auto& loc : groups[gi].locations)
      if (loc.ref_m && loc.mean_abs_mm) pts.push_back({*loc.ref_m, &loc});
    if (pts.empty()) continue;
    std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    const std::string c = Colour(gi);
    s << "<polyline fill=\"none\" stroke=\"" << c << "\" stroke-width=\"1.5\" points=\"";
    for (const auto& [d, loc] : pts) s << P(x.Map(d)) << "," << P(y.Map(*loc->mean_abs_mm)) << " ";
    s << "\"/>";
    for (const auto& [d, loc] : pts) {
      const double px = x.Map(d), py = y.Map(*loc->mean_abs_mm);
      s << "<circle cx=\"" << P(px) << "\" cy=\"" << P(py) << "\" r=\"4.5\" fill=\"" << c << "\"/>";
    }
  }
  Frame(s, l, t, w - r, h - b);
  s << "</svg>";
  return s.str();
}

struct Path {
  std::string label;
  std::vector<std::pair<double, double>> xy;
};

// Plan view of the site: walls, the robot's paths and the commanded dots.
std::string PlanView(const std::vector<std::array<double, 4>>& walls, const std::vector<Path>& paths,
                     const std::vector<Dot>& dots, const std::vector<std::string>& locations) {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  auto grow = [&](double x, double y) {
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
  };
  for (const auto& w : walls) {
    grow(w[0], w[1]);
    grow(w[2], w[3]);
  }
  for (const auto& p : paths)
    for (const auto& q : p.xy) grow(q.first, q.second);
  for (const auto& d : dots)
    if (d.commanded_xy) grow(d.commanded_xy->first, d.commanded_xy->second);
  const double pad = 0.6;
  x0 -= pad, y0 -= pad, x1 += pad, y1 += pad;
  const double m = 36, maxw = 1060, maxh = 680;
  const double sc = std::min((maxw - 2 * m) / (x1 - x0), (maxh - 2 * m) / (y1 - y0));
  const double w = (x1 - x0) * sc + 2 * m, h = (y1 - y0) * sc + 2 * m;
  auto X = [&](double x) { return m + (x - x0) * sc; };
  auto Y = [&](double y) { return h - m - (y - y0) * sc; };
  std::ostringstream s;
  s << SvgOpen(w, h, "Plan view of the site");
  const double step = NiceStep(std::max(x1 - x0, y1 - y0), 10);
  for (double gx = std::ceil(x0 / step) * step; gx <= x1; gx += step)
    s << "<line class=\"grid\" x1=\"" << P(X(gx)) << "\" x2=\"" << P(X(gx)) << "\" y1=\"" << P(m) << "\" y2=\""
      << P(h - m) << "\"/><text class=\"tick\" x=\"" << P(X(gx)) << "\" y=\"" << P(h - m + 14)
      << "\" text-anchor=\"middle\">" << TickLabel(gx) << "</text>";
  for (double gy = std::ceil(y0 / step) * step; gy <= y1; gy += step)
    s << "<line class=\"grid\" x1=\"" << P(m) << "\" x2=\"" << P(w - m) << "\" y1=\"" << P(Y(gy)) << "\" y2=\""
      << P(Y(gy)) << "\"/><text class=\"tick\" x=\"" << P(m - 4) << "\" y=\"" << P(Y(gy) + 3.5)
      << "\" text-anchor=\"end\">" << TickLabel(gy) << "</text>";
  s << "<text class=\"axl\" x=\"" << P(w - m) << "\" y=\"" << P(h - 6) << "\" text-anchor=\"end\">x [m]</text>"
    << "<text class=\"axl\" x=\"6\" y=\"" << P(m - 10) << "\">y [m]</text>";
  for (const auto& wl : walls)
    s << "<line class=\"wall\" x1=\"" << P(X(wl[0])) << "\" y1=\"" << P(Y(wl[1])) << "\" x2=\"" << P(X(wl[2]))
      << "\" y2=\"" << P(Y(wl[3])) << "\"/>";
  for (std::size_t i = 0; i < paths.size(); ++i) {
    const auto& p = paths[i];
    if (p.xy.empty()) continue;
    const std::string c = Colour(i);
    s << "<polyline fill=\"none\" stroke=\"" << c << "\" stroke-width=\"2\" stroke-opacity=\".85\" "
      << "stroke-linejoin=\"round\" points=\"";
    for (const auto& q : p.xy) s << P(X(q.first)) << "," << P(Y(q.second)) << " ";
    s << "\"/><circle cx=\"" << P(X(p.xy.front().first)) << "\" cy=\"" << P(Y(p.xy.front().second))
      << "\" r=\"4\" fill=\"#fff\" stroke=\"" << c << "\" stroke-width=\"2\"/><circle cx=\"" << P(X(p.xy.back().first))
      << "\" cy=\"" << P(Y(p.xy.back().second)) << "\" r=\"4\" fill=\"" << c << "\"/>";
  }
  for (std::size_t li = 0; li < locations.size(); ++li) {
    double sx = 0, sy = 0;
    int n = 0;
    for (const auto& d : dots) {
      if (d.location != locations[li] || !d.commanded_xy) continue;
      const double px = X(d.commanded_xy->first), py = Y(d.commanded_xy->second);
      s << "<rect x=\"" << P(px - 3) << "\" y=\"" << P(py - 3) << "\" width=\"6\" height=\"6\" class=\""
        << (d.placed() ? "dotok" : "dotbad") << "\" transform=\"rotate(45 " << P(px) << " " << P(py) << ")\"/>";
      sx += px;
      sy += py;
      ++n;
    }
    if (n)
      s << "<text class=\"loc\" x=\"" << P(sx / n + 9) << "\" y=\"" << P(sy / n - 9) << "\">" << Esc(locations[li])
        << "</text>";
  }
  s << "</svg>";
  return s.str();
}

// ---------------------------------------------------------------------------
// Tables of figures: nested JSON flattened into rows, statistics on one line.

std::pair<std::string, std::string> PrettyKey(const std::string& key) {
  static const std::vector<std::pair<std::string, std::string>> units = {
      {"_ms", " ms"}, {"_us", " \xC2\xB5s"}, {"_mm", " mm"}, {"_deg", "\xC2\xB0"}, {"_m", " m"}, {"_s", " s"}};
  std::string k = key, unit;
  for (const auto& [suffix, u] : units)
    if (k.size() > suffix.size() && k.compare(k.size() - suffix.size(), suffix.size(), suffix) == 0) {
      k.erase(k.size() - suffix.size());
      unit = u;
      break;
    }
  std::replace(k.begin(), k.end(), '_', ' ');
  return {k, unit};
}

bool IsStats(const json& j) { return j.is_object() && j.contains("median") && j["median"].is_number(); }

std::string ScalarText(const json& v, const std::string& unit) {
  if (v.is_null()) return kNa;
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  if (v.is_number()) return FmtAuto(v.get<double>()) + Esc(unit);
  if (v.is_string()) return Esc(v.get<std::string>());
  return Esc(v.dump().substr(0, 120));
}

struct Row {
  std::string key, value, cls;
};

// The headline figures first, the rest in key order.
std::vector<json::const_iterator> Ordered(const json& j) {
  static const std::vector<std::string> first = {
      "goals", "goals_reached", "collisions", "min_clearance_m", "arm_min_clearance_m", "replans", "planning_time_ms",
      "solve_time_ms", "solve_cpu_time_ms", "controller_step_us", "final_ee_error_m", "final_ee_error_deg", "position_rmse_m", "yaw_rmse_deg",
      "max_position_error_m", "distance_travelled_m"};
  std::vector<json::const_iterator> out;
  for (const auto& k : first)
    if (j.contains(k)) out.push_back(j.find(k));
  for (auto it = j.begin(); it != j.end(); ++it)
    if (std::find(first.begin(), first.end(), it.key()) == first.end()) out.push_back(it);
  return out;
}

void Flatten(const json& j, const std::string& prefix, std::vector<Row>& rows, int depth = 0) {
  for (const auto& it : Ordered(j)) {
    const auto [name, unit] = PrettyKey(it.key());
    const std::string key = prefix.empty() ? name : prefix + " \xC2\xB7 " + name;
    const json& v = it.value();
    std::string cls;
    if (v.is_number() && v.get<double>() > 0 &&
        (it.key().find("collision") != std::string::npos || it.key().find("violation") != std::string::npos ||
         it.key() == "failed" || it.key() == "dropouts_failed"))
      cls = "bad";
    if (IsStats(v)) {
      std::ostringstream s;
      const char* sep = "";
      for (const char* f : {"median", "p95", "p99", "max"})
        if (v.contains(f) && v[f].is_number()) {
          s << sep << "<span class=\"k\">" << f << "</span> " << FmtAuto(v[f].get<double>());
          sep = " &#183; ";
        }
      s << Esc(unit);
      if (v.contains("count") && v["count"].is_number()) s << " <span class=\"k\">(n=" << v["count"].get<double>() << ")</span>";
      rows.push_back({key, s.str(), cls});
    } else if (v.is_object() && depth < 3) {
      Flatten(v, key, rows, depth + 1);
    } else if (v.is_array() && !v.empty() && v[0].is_object() && depth < 3) {
      for (std::size_t i = 0; i < std::min<std::size_t>(v.size(), 8); ++i)
        Flatten(v[i], key + " " + std::to_string(i + 1), rows, depth + 1);
      if (v.size() > 8) rows.push_back({key, std::to_string(v.size() - 8) + " more not shown", ""});
    } else if (v.is_array()) {
      std::string s = "[";
      for (std::size_t i = 0; i < std::min<std::size_t>(v.size(), 6); ++i) s += (i ? ", " : "") + ScalarText(v[i], "");
      s += v.size() > 6 ? ", &#8230;]" : "]";
      rows.push_back({key, s + Esc(unit), cls});
    } else {
      rows.push_back({key, ScalarText(v, unit), cls});
    }
  }
}

std::string FiguresCard(const json& r, const std::string& field, const std::string& title) {
  std::ostringstream s;
  s << "<div class=\"card\"><h3>" << Esc(title) << "</h3>";
  const json* j = Obj(r, field, "");
  if (!j || j->empty()) {
    s << "<p>" << kNa << "</p></div>";
    return s.str();
  }
  std::vector<Row> rows;
  Flatten(*j, "", rows);
  s << "<table class=\"kv\">";
  for (const auto& row : rows)
    s << "<tr" << (row.cls.empty() ? "" : " class=\"" + row.cls + "\"") << "><th>" << Esc(row.key) << "</th><td>"
      << row.value << "</td></tr>";
  s << "</table></div>";
  return s.str();
}

// ---------------------------------------------------------------------------

const char* kCss = R"(
:root{--fg:#0f172a;--mut:#64748b;--line:#e2e8f0;--bg:#f8fafc;--ok:#15803d;--okbg:#dcfce7;--bad:#b91c1c;--badbg:#fee2e2;--warn:#a16207;--warnbg:#fef9c3}
*{box-sizing:border-box}
body{margin:0;background:var(--bg);color:var(--fg);font:14px/1.45 system-ui,-apple-system,"Segoe UI",Roboto,"Helvetica Neue",Arial,sans-serif}
main{max-width:1180px;margin:0 auto;padding:24px 28px 48px}
header{display:flex;flex-wrap:wrap;align-items:center;gap:12px 18px;margin-bottom:6px}
h1{font-size:24px;margin:0;font-weight:650;letter-spacing:-.01em}
h2{font-size:17px;margin:30px 0 10px;padding-bottom:5px;border-bottom:2px solid var(--line);font-weight:650}
h3{font-size:14px;margin:0 0 8px;font-weight:650}
p{margin:6px 0}
nav{font-size:13px;color:var(--mut);margin:4px 0 14px}nav a{color:#2563eb;text-decoration:none;margin-right:12px}
.sub{color:var(--mut);font-size:13px}
.badge{display:inline-block;padding:2px 10px;border-radius:999px;font-weight:600;font-size:12px;letter-spacing:.02em}
header .badge{font-size:14px;padding:4px 14px}
.ok{color:var(--ok);background:var(--okbg)}.bad{color:var(--bad);background:var(--badbg)}.warn{color:var(--warn);background:var(--warnbg)}.neutral{color:#334155;background:#e2e8f0}
.meta{display:grid;grid-template-columns:repeat(auto-fill,minmax(150px,1fr));gap:10px;margin:14px 0}
.meta div{background:#fff;border:1px solid var(--line);border-radius:8px;padding:8px 12px}
.meta b{display:block;font-size:18px;font-weight:650;font-variant-numeric:tabular-nums}
.meta div>span{color:var(--mut);font-size:12px;text-transform:uppercase;letter-spacing:.04em}
.card{background:#fff;border:1px solid var(--line);border-radius:8px;padding:12px 14px;margin:10px 0;overflow-x:auto}
.row{display:flex;flex-wrap:wrap;gap:12px;align-items:flex-start}.row>.card{margin:0;flex:0 1 auto}.row>.card table{width:auto}
.cols{display:grid;grid-template-columns:repeat(auto-fit,minmax(320px,1fr));gap:12px}
table{border-collapse:collapse;font-variant-numeric:tabular-nums;width:100%}
th,td{padding:4px 9px;border-bottom:1px solid var(--line);text-align:left;vertical-align:top}
thead th{background:#f1f5f9;font-weight:600;font-size:12px;color:#334155}
td.n,th.n{text-align:right}td.paper{color:var(--mut)}
tbody tr:nth-child(even){background:#fbfdff}
table.kv{font-size:13px}table.kv th{font-weight:500;color:#334155;width:44%}table.kv tr.bad td,table.kv tr.bad th{color:var(--bad);background:var(--badbg)}
.k{color:var(--mut);font-size:12px}.nw{white-space:nowrap}
tr.fail td{background:#fff5f5}
.na{color:var(--mut);font-style:italic}
.note{fill:var(--mut);font-size:10px}
.legend{color:var(--mut);font-size:12px;margin:4px 0 0}
.sw{display:inline-block;width:18px;height:3px;vertical-align:middle;margin:0 4px 0 10px}
svg{display:block;font-family:inherit}
svg .grid{stroke:#eef2f7}svg .frame{fill:none;stroke:#cbd5e1}svg .zero{stroke:#94a3b8;stroke-dasharray:3 3}
svg .tick{font-size:10.5px;fill:#475569}svg .axl{font-size:11px;fill:#334155}svg .ptitle{font-size:12.5px;font-weight:600;fill:var(--fg)}
svg .paper{stroke:#0f172a;stroke-width:1.5;stroke-dasharray:4 3}svg .paperline{fill:none;stroke:#0f172a;stroke-width:1;stroke-dasharray:4 3}
svg .wall{stroke:#334155;stroke-width:4;stroke-linecap:round}svg .dotok{fill:#15803d}svg .dotbad{fill:#b91c1c}
svg .loc{font-size:14px;font-weight:700;fill:#0f172a;paint-order:stroke;stroke:#fff;stroke-width:3px}
.events{max-height:360px;overflow-y:auto}
figure{margin:0;background:#fff;border:1px solid var(--line);border-radius:8px;padding:8px}
figure img{display:block;width:100%;height:auto;border-radius:4px}
figcaption{font-size:12.5px;color:#334155;margin-top:6px}
.imgs{display:grid;grid-template-columns:repeat(auto-fill,minmax(340px,1fr));gap:12px}
details>summary{cursor:pointer;color:#2563eb;font-size:13px;margin:4px 0}
footer{margin-top:36px;color:var(--mut);font-size:12px}
)";

void Header(std::ostringstream& h, const json& r, const std::vector<Dot>& dots) {
  const std::string scenario = Str(r, "scenario", "").value_or("unnamed scenario");
  const auto status = Str(r, "status", "");
  h << "<header><h1>" << Esc(scenario) << "</h1>"
    << (status ? Badge(*status) : std::string("<span class=\"badge neutral\">status not in this run</span>"))
    << "</header>";
  std::string sub = "Waco twin run report";
  if (auto f = Str(r, "scenario_file", "")) sub += " &#183; " + Esc(*f);
  if (const json* b = Obj(r, "build", ""))
    if (auto git = Str(*b, "git", "build")) sub += " &#183; build " + Esc(*git);
  h << "<div class=\"sub\">" << sub << "</div>";
  h << "<div class=\"meta\">";
  auto cell = [&](const std::string& label, const std::string& value) {
    h << "<div><span>" << label << "</span><b>" << value << "</b></div>";
  };
  const json* seed = Get(r, "seed");
  if (seed && !seed->is_number()) Wrong("seed", "a number", *seed);
  cell("Seed", seed ? Esc(seed->dump()) : kNa);
  cell("Simulated", NaOr(Num(r, "sim_time_s", ""), 1, " s"));
  cell("Wall time", NaOr(Num(r, "wall_time_s", ""), 1, " s"));
  cell("Real-time factor", NaOr(Num(r, "real_time_factor", ""), 1, "&#215;"));
  if (!dots.empty()) {
    int placed = 0;
    for (const auto& d : dots) placed += d.placed();
    h << "<div><span>Dots placed</span><b class=\"" << (placed == static_cast<int>(dots.size()) ? "okt" : "badt")
      << "\">" << placed << " / " << dots.size() << "</b></div>";
  } else {
    cell("Dots placed", kNa);
  }
  h << "</div>";
  h << "<nav><a href=\"#accuracy\">Accuracy vs. paper</a><a href=\"#errors\">Error plots</a><a href=\"#plan\">Plan view</a>"
       "<a href=\"#figures\">Navigation &amp; control</a><a href=\"#tasks\">Tasks</a><a href=\"#events\">Events</a>"
       "<a href=\"#renders\">Renders</a></nav>";
}

void Accuracy(std::ostringstream& h, const std::vector<Group>& groups) {
  h << "<h2 id=\"accuracy\">Positioning accuracy vs. the paper (Table I)</h2>";
  h << "<div class=\"row\"><div class=\"card\"><h3>Paper, Table I: mean positioning errors</h3>"
       "<table><thead><tr><th></th>";
  for (const auto& p : PaperTableI()) h << "<th class=\"n\">" << p.location << "</th>";
  h << "</tr></thead><tbody><tr><th>Mean absolute error [mm]</th>";
  for (const auto& p : PaperTableI()) h << "<td class=\"n\">" << Fmt(p.mean_abs_error_mm, 1) << "</td>";
  h << "</tr><tr><th>Mean relative error [mm]</th>";
  for (const auto& p : PaperTableI()) h << "<td class=\"n\">" << Fmt(p.mean_rel_error_mm, 1) << "</td>";
  h << "</tr><tr><th>Lateral reference distance [m]</th>";
  for (const auto& p : PaperTableI()) h << "<td class=\"n\">" << Fmt(p.lateral_reference_distance_m, 1) << "</td>";
  h << "</tr></tbody></table><p class=\"legend\">3&#215;3 dot pattern per location; reference<br>distances from the discussion in Sec. IV-C.</p></div>";
  bool any = false;
  for (const auto& g : groups)
    for (const auto& l : g.locations) any |= l.mean_abs_mm.has_value();
  if (any) {
    h << "<div class=\"card\">" << DistancePlot(groups) << "<p class=\"legend\"><span style=\"color:#0f172a\">&#9632;</span> "
      << "paper (Table I)";
    for (std::size_t gi = 0; gi < groups.size(); ++gi)
      h << " &#160; <span style=\"color:" << Colour(gi) << "\">&#9679;</span> twin: " << Esc(GroupTitle(groups[gi].name));
    h << "</p></div>";
  }
  h << "</div>";
  if (groups.empty()) {
    h << "<p>Twin figures: " << kNa << " (no dots, no summary).</p>";
    return;
  }
  for (const auto& g : groups) {
    h << "<div class=\"card\"><h3>Twin: " << Esc(GroupTitle(g.name)) << "</h3>";
    h << "<table><thead><tr><th rowspan=\"2\">Location</th><th rowspan=\"2\" class=\"n\">Dots</th>"
         "<th colspan=\"2\" class=\"n\">Lateral ref. distance [m]</th><th colspan=\"2\" class=\"n\">Mean abs. error [mm]</th>"
         "<th colspan=\"2\" class=\"n\">Mean rel. error [mm]</th></tr><tr>";
    for (int i = 0; i < 3; ++i) h << "<th class=\"n\">twin</th><th class=\"n\">paper</th>";
    h << "</tr></thead><tbody>";
    for (const auto& l : g.locations) {
      const PaperLocation* p = Paper(l.location);
      auto paper = [&](double v) { return p ? "<td class=\"n paper\">" + Fmt(v, 1) + "</td>" : "<td class=\"n paper\">&#8212;</td>"; };
      auto twin = [&](const std::optional<double>& v, int dec) {  // small twin errors get one more digit
        return "<td class=\"n\">" + (v ? "<b>" + Fmt(*v, std::abs(*v) < 1 ? dec + 1 : dec) + "</b>" : std::string(kNa)) +
               "</td>";
      };
      h << "<tr><td>" << Esc(l.location.empty() ? "(none)" : l.location) << "</td><td class=\"n\">" << l.dots << "</td>"
        << twin(l.ref_m, 1) << paper(p ? p->lateral_reference_distance_m : 0) << twin(l.mean_abs_mm, 1)
        << paper(p ? p->mean_abs_error_mm : 0) << twin(l.mean_rel_mm, 1) << paper(p ? p->mean_rel_error_mm : 0)
        << "</tr>";
    }
    h << "</tbody></table>";
    if (g.grows)
      h << "<p class=\"legend\">Absolute error grows with the lateral reference distance: "
        << (*g.grows ? "<span class=\"badge ok\">yes</span>" : "<span class=\"badge warn\">no</span>")
        << " (paper: yes, A &lt; C &lt; B)</p>";
    h << "</div>";
  }
}

void ErrorPlots(std::ostringstream& h, const std::vector<Group>& groups) {
  h << "<h2 id=\"errors\">Error distributions</h2>";
  bool any = false;
  for (const auto& g : groups)
    for (const auto& l : g.locations) any |= !l.abs_mm.empty();
  if (!any) {
    h << "<p>Per-dot errors: " << kNa << ".</p>";
    return;
  }
  h << "<p class=\"legend\">Box: quartiles; whiskers: total spread; dots: single measurements; &#9671; twin mean; "
       "dashed line: paper mean (Table I). Relative errors are over all dot pairs of a location, as in the paper.</p>";
  for (const auto& g : groups) {
    std::vector<BoxSeries> abs, rel;
    for (std::size_t i = 0; i < g.locations.size(); ++i) {
      const auto& l = g.locations[i];
      const PaperLocation* p = Paper(l.location);
      const std::string c = Colour(i);
      abs.push_back({l.location, l.abs_mm, p ? std::optional<double>(p->mean_abs_error_mm) : std::nullopt, c});
      rel.push_back({l.location, l.rel_mm, p ? std::optional<double>(p->mean_rel_error_mm) : std::nullopt, c});
    }
    h << "<div class=\"card\"><h3>" << Esc(GroupTitle(g.name)) << "</h3><div class=\"row\">"
      << BoxPlot("Absolute error per location", "abs. error [mm]", abs)
      << BoxPlot("Relative error per location", "rel. error [mm]", rel)
      << "</div><p class=\"legend\">Lateral vs. vertical error of each dot (mm, commanded point at the origin, "
         "+ mean):</p><div class=\"row\">";
    for (std::size_t i = 0; i < g.locations.size(); ++i) {
      const auto& l = g.locations[i];
      h << ScatterPanel("Location " + l.location + " (n=" + std::to_string(l.lat_vert.size()) + ")", l.lat_vert, Colour(i));
    }
    h << "</div></div>";
  }
}

void Dots(std::ostringstream& h, const std::vector<Dot>& dots) {
  if (dots.empty()) return;
  h << "<details" << (dots.size() <= 30 ? " open" : "") << "><summary>All " << dots.size()
    << " dots</summary><div class=\"card\"><table><thead><tr><th>Dot</th><th>Group</th><th>Loc.</th>"
       "<th class=\"n\">abs [mm]</th><th class=\"n\">lateral [mm]</th><th class=\"n\">vertical [mm]</th>"
       "<th class=\"n\">normal [mm]</th><th>Result</th></tr></thead><tbody>";
  auto n = [](const std::optional<double>& v) { return "<td class=\"n\">" + (v ? Fmt(*v, 2) : "&#8212;") + "</td>"; };
  for (const auto& d : dots) {
    h << "<tr" << (d.placed() ? "" : " class=\"fail\"") << "><td>" << Esc(d.id) << "</td><td>" << Esc(d.group)
      << "</td><td>" << Esc(d.location) << "</td>" << n(d.abs_mm) << n(d.lat_mm) << n(d.vert_mm) << n(d.normal_mm)
      << "<td>"
      << (d.placed() ? "<span class=\"badge ok\">placed</span>"
                     : "<span class=\"badge bad\">no dot</span> " + Esc(d.failure))
      << "</td></tr>";
  }
  h << "</tbody></table></div></details>";
}

void Plan(std::ostringstream& h, const json& r, const std::vector<Dot>& dots, const std::vector<Group>& groups,
          const std::string& dir) {
  h << "<h2 id=\"plan\">Plan view</h2>";
  std::vector<std::array<double, 4>> walls;
  std::optional<std::string> plan_image;
  if (const json* site = Obj(r, "site", "")) {
    if (const json* w = Arr(*site, "walls", "site"))
      for (std::size_t i = 0; i < w->size(); ++i) {
        const json& e = (*w)[i];
        const std::string p = Index("site.walls", i);
        if (e.is_array() && e.size() == 4 && std::all_of(e.begin(), e.end(), [](const json& v) { return v.is_number(); }))
          walls.push_back({e[0].get<double>(), e[1].get<double>(), e[2].get<double>(), e[3].get<double>()});
        else if (e.is_array() && e.size() == 2) {
          const auto a = Xy(e[0], p + "[0]"), b = Xy(e[1], p + "[1]");
          walls.push_back({a->first, a->second, b->first, b->second});
        } else
          Wrong(p, "[x0, y0, x1, y1]", e);
      }
    plan_image = Str(*site, "plan_image", "site");
  }
  std::vector<Path> paths;
  if (const json* ps = Arr(r, "paths", ""))
    for (std::size_t i = 0; i < ps->size(); ++i) {
      const std::string p = Index("paths", i);
      RequireObject((*ps)[i], p);
      Path path;
      path.label = Str((*ps)[i], "label", p).value_or("path " + std::to_string(i + 1));
      if (const json* xy = Arr((*ps)[i], "xy_m", p))
        for (std::size_t k = 0; k < xy->size(); ++k)
          if (auto q = Xy((*xy)[k], Index(Join(p, "xy_m"), k))) path.xy.push_back(*q);
      paths.push_back(path);
    }
  bool any_dot_xy = false;
  for (const auto& d : dots) any_dot_xy |= d.commanded_xy.has_value();
  if (walls.empty() && paths.empty() && !any_dot_xy) {
    if (plan_image) {
      if (auto data = ReadBinary(dir + "/" + *plan_image))
        h << "<figure><img alt=\"plan view\" src=\"data:" << MimeOf(*plan_image) << ";base64," << Base64(*data)
          << "\"><figcaption>" << Esc(*plan_image) << "</figcaption></figure>";
      else
        h << "<p>Plan image " << Esc(*plan_image) << ": <span class=\"na\">file missing</span></p>";
    } else {
      h << "<p>Site, paths and task locations: " << kNa << ".</p>";
    }
    return;
  }
  std::set<std::string> seen;
  std::vector<std::string> locations;
  for (const auto& g : groups)
    for (const auto& l : g.locations)
      if (seen.insert(l.location).second) locations.push_back(l.location);
  for (const auto& d : dots)
    if (seen.insert(d.location).second) locations.push_back(d.location);
  h << "<div class=\"card\">" << PlanView(walls, paths, dots, locations) << "<p class=\"legend\">";
  if (!walls.empty()) h << "<span class=\"sw\" style=\"background:#334155;height:4px\"></span>walls";
  else h << "walls: " << kNa;
  for (std::size_t i = 0; i < paths.size(); ++i)
    h << "<span class=\"sw\" style=\"background:" << Colour(i) << "\"></span>" << Esc(paths[i].label) << " ("
      << paths[i].xy.size() << " points)";
  if (paths.empty()) h << " &#183; robot paths: " << kNa;
  h << " &#183; &#9675; start, &#9679; end &#183; <span style=\"color:#15803d\">&#9670;</span> commanded dot "
       "(placed), <span style=\"color:#b91c1c\">&#9670;</span> not placed</p></div>";
  if (plan_image)
    if (auto data = ReadBinary(dir + "/" + *plan_image))
      h << "<figure><img alt=\"plan view\" src=\"data:" << MimeOf(*plan_image) << ";base64," << Base64(*data)
        << "\"><figcaption>" << Esc(*plan_image) << "</figcaption></figure>";
}

void Figures(std::ostringstream& h, const json& r) {
  h << "<h2 id=\"figures\">Navigation, MPC and estimator</h2><div class=\"cols\">"
    << FiguresCard(r, "navigation", "Navigation") << FiguresCard(r, "mpc", "Whole-body MPC")
    << FiguresCard(r, "estimator", "State estimator") << "</div>";
}

void Tasks(std::ostringstream& h, const json& r) {
  h << "<h2 id=\"tasks\">Tasks</h2>";
  const json* ts = Arr(r, "task_status", "");
  const json* st = Arr(r, "stations", "");
  if ((!ts || ts->empty()) && (!st || st->empty())) {
    h << "<p>Task status: " << kNa << ".</p>";
    return;
  }
  if (ts && !ts->empty()) {
    h << "<div class=\"card\"><table><thead><tr><th>Task</th><th>Type</th><th>Status</th><th>Loc.</th><th>Group</th>"
         "<th class=\"n\">start [s]</th><th class=\"n\">end [s]</th><th class=\"n\">reach error [mm]</th><th>HAL</th>"
         "<th>Reason</th></tr></thead><tbody>";
    for (std::size_t i = 0; i < ts->size(); ++i) {
      const std::string p = Index("task_status", i);
      const json& t = (*ts)[i];
      RequireObject(t, p);
      const std::string state = Str(t, "status", p).value_or(Str(t, "state", p).value_or("unknown"));
      std::string hal = "&#8212;";
      if (const json* hj = Obj(t, "hal", p)) {
        const auto hs = Str(*hj, "status", Join(p, "hal"));
        const auto fe = Num(*hj, "final_error_m", Join(p, "hal"));
        hal = (hs ? Badge(*hs) : "") + (fe ? " " + Fmt(*fe * 1000, 1) + " mm" : "");
      }
      const auto reach = Num(t, "estimated_reach_error_m", p);
      auto num = [](const std::optional<double>& v, double k) {
        return "<td class=\"n\">" + (v ? Fmt(*v * k, 1) : "&#8212;") + "</td>";
      };
      h << "<tr" << (StatusClass(state) == "bad" ? " class=\"fail\"" : "") << "><td>"
        << Esc(Str(t, "id", p).value_or("")) << "</td><td>" << Esc(Str(t, "type", p).value_or("")) << "</td><td>"
        << Badge(state) << "</td><td>" << Esc(Str(t, "location", p).value_or("")) << "</td><td>"
        << Esc(Str(t, "group", p).value_or("")) << "</td>" << num(Num(t, "t_start_s", p), 1)
        << num(Num(t, "t_end_s", p), 1) << num(reach, 1000) << "<td class=\"nw\">" << hal << "</td><td>"
        << Esc(Str(t, "reason", p).value_or("")) << "</td></tr>";
    }
    h << "</tbody></table></div>";
  }
  if (st && !st->empty()) {
    h << "<div class=\"card\"><h3>Stations</h3><table><thead><tr><th>Station</th><th>Group</th><th>Loc.</th>"
         "<th>Status</th><th>HAL</th><th class=\"n\">HAL correction [mm]</th><th class=\"n\">HAL error after [mm]</th>"
         "<th class=\"n\">beams used</th><th class=\"n\">outliers</th><th class=\"n\">collisions</th><th>Failure</th>"
         "</tr></thead><tbody>";
    for (std::size_t i = 0; i < st->size(); ++i) {
      const std::string p = Index("stations", i);
      const json& t = (*st)[i];
      RequireObject(t, p);
      const std::string state = Str(t, "status", p).value_or("unknown");
      std::string hal = "&#8212;", corr = "&#8212;", err = "&#8212;", used = "&#8212;", outl = "&#8212;";
      if (const json* hj = Obj(t, "hal", p)) {
        const std::string hp = Join(p, "hal");
        if (auto hs = Str(*hj, "status", hp)) hal = Badge(*hs);
        if (const json* c = Get(*hj, "correction_m")) {
          if (!c->is_array()) Wrong(Join(hp, "correction_m"), "an array", *c);
          double n2 = 0;
          for (const auto& v : *c)
            if (v.is_number()) n2 += v.get<double>() * v.get<double>();
          corr = Fmt(1000 * std::sqrt(n2), 1);
        }
        if (auto fe = Num(*hj, "final_error_m", hp)) err = Fmt(*fe * 1000, 2);
        auto bu = Num(*hj, "beams_used", hp), bt = Num(*hj, "beams", hp);
        if (bu) used = FmtAuto(*bu) + (bt ? " / " + FmtAuto(*bt) : "");
        if (auto o = Num(*hj, "outliers", hp)) outl = FmtAuto(*o);
      }
      const auto coll = Num(t, "collisions", p);
      h << "<tr" << (StatusClass(state) == "bad" ? " class=\"fail\"" : "") << "><td>"
        << Esc(Str(t, "name", p).value_or("")) << "</td><td>" << Esc(Str(t, "group", p).value_or("")) << "</td><td>"
        << Esc(Str(t, "location", p).value_or("")) << "</td><td>" << Badge(state) << "</td><td>" << hal
        << "</td><td class=\"n\">" << corr << "</td><td class=\"n\">" << err << "</td><td class=\"n\">" << used
        << "</td><td class=\"n\">" << outl << "</td><td class=\"n\">" << (coll ? FmtAuto(*coll) : "&#8212;")
        << "</td><td>" << Esc(Str(t, "failure", p).value_or("")) << "</td></tr>";
    }
    h << "</tbody></table></div>";
  }
}

// The surfaces HAL found off the model (with the estimator as its prior): per
// location and component, how far and how consistently, beside the tolerance.
void Deviations(std::ostringstream& h, const json& r) {
  const json* ts = Arr(r, "task_status", "");
  if (!ts) return;
  struct Acc {
    std::vector<double> mm;
    double tol_mm = 0.0;
  };
  std::map<std::pair<std::string, std::string>, Acc> by;
  for (std::size_t i = 0; i < ts->size(); ++i) {
    const std::string p = Index("task_status", i);
    const json* hj = Obj((*ts)[i], "hal", p);
    if (!hj) continue;
    const std::string hp = Join(p, "hal");
    const json* used = Get(*hj, "used_prior");
    if (!used || !used->is_boolean() || !used->get<bool>()) continue;
    const json* sf = Arr(*hj, "surfaces", hp);
    if (!sf) continue;
    const std::string loc = Str((*ts)[i], "location", p).value_or("");
    for (std::size_t k = 0; k < sf->size(); ++k) {
      const std::string sp = Index(Join(hp, "surfaces"), k);
      RequireObject((*sf)[k], sp);
      const auto off = Num((*sf)[k], "offset_mm", sp);
      if (!off) continue;
      Acc& a = by[{loc, Str((*sf)[k], "component", sp).value_or("?")}];
      a.mm.push_back(*off);
      a.tol_mm = Num((*sf)[k], "tolerance_mm", sp).value_or(0.0);
    }
  }
  if (by.empty()) return;
  h << "<div class=\"card\"><h3>As-built deviations found by HAL</h3><p>HAL fuses the estimator's position with "
       "the beams, each referenced surface allowed an offset along its normal within its as-built tolerance "
       "(docs/hal.md). The offsets it settled on, per location:</p><table><thead><tr><th>Loc.</th><th>Surface</th>"
       "<th class=\"n\">HAL runs</th><th class=\"n\">mean offset [mm]</th><th class=\"n\">min [mm]</th>"
       "<th class=\"n\">max [mm]</th><th class=\"n\">tolerance (1&#963;) [mm]</th></tr></thead><tbody>";
  for (const auto& [key, a] : by) {
    double sum = 0;
    for (double v : a.mm) sum += v;
    const double mean = sum / a.mm.size();
    const bool big = std::abs(mean) > a.tol_mm;
    h << "<tr><td>" << Esc(key.first) << "</td><td>" << Esc(key.second) << "</td><td class=\"n\">" << a.mm.size()
      << "</td><td class=\"n" << (big ? " badt" : "") << "\">" << Fmt(mean, 1) << "</td><td class=\"n\">"
      << Fmt(*std::min_element(a.mm.begin(), a.mm.end()), 1) << "</td><td class=\"n\">"
      << Fmt(*std::max_element(a.mm.begin(), a.mm.end()), 1) << "</td><td class=\"n\">" << Fmt(a.tol_mm, 1)
      << "</td></tr>";
  }
  h << "</tbody></table></div>";
}

void Events(std::ostringstream& h, const json& r) {
  h << "<h2 id=\"events\">Events</h2>";
  const json* ev = Arr(r, "events", "");
  if (!ev || ev->empty()) {
    h << "<p>Events: " << kNa << ".</p>";
    return;
  }
  const std::size_t shown = std::min<std::size_t>(ev->size(), 400);
  h << "<div class=\"card events\"><table><thead><tr><th class=\"n\">t [s]</th><th>Event</th></tr></thead><tbody>";
  for (std::size_t i = 0; i < shown; ++i) {
    const json& e = (*ev)[i];
    std::string t = "", text;
    if (e.is_object()) {
      if (auto ts = Num(e, "t_s", Index("events", i))) t = Fmt(*ts, 2);
      for (auto it = e.begin(); it != e.end(); ++it) {
        if (it.key() == "t_s") continue;
        if (!text.empty()) text += " &#183; ";
        if (it.key() != "what") text += "<span class=\"k\">" + Esc(it.key()) + "</span> ";
        text += it.value().is_string() ? Esc(it.value().get<std::string>()) : Esc(it.value().dump().substr(0, 160));
      }
    } else {
      text = e.is_string() ? Esc(e.get<std::string>()) : Esc(e.dump().substr(0, 160));
    }
    const bool bad = text.find("fail") != std::string::npos || text.find("collision") != std::string::npos ||
                     text.find("abort") != std::string::npos;
    h << "<tr" << (bad ? " class=\"fail\"" : "") << "><td class=\"n\">" << t << "</td><td>" << text << "</td></tr>";
  }
  h << "</tbody></table>";
  if (ev->size() > shown) h << "<p class=\"legend\">" << ev->size() - shown << " later events not shown.</p>";
  h << "</div>";
}

void Renders(std::ostringstream& h, const json& r, const std::string& dir) {
  h << "<h2 id=\"renders\">Renders</h2>";
  std::vector<std::pair<std::string, std::string>> images;  // file, caption
  std::set<std::string> listed;
  auto add = [&](const std::string& file, const std::string& caption) {
    if (file.empty() || !listed.insert(file).second) return;
    images.push_back({file, caption});
  };
  if (const json* im = Arr(r, "images", ""))
    for (std::size_t i = 0; i < im->size(); ++i) {
      const json& e = (*im)[i];
      const std::string p = Index("images", i);
      if (e.is_string()) {
        add(e.get<std::string>(), e.get<std::string>());
      } else {
        RequireObject(e, p);
        const std::string f = Str(e, "file", p).value_or("");
        if (f.empty()) throw FieldError(Join(p, "file"), "missing: an image entry names its file");
        add(f, Str(e, "caption", p).value_or(f));
      }
    }
  for (const char* key : {"renders", "station_renders"})
    if (const json* list = Arr(r, key, "")) {
      for (const auto& e : *list) {
        if (e.is_string()) add(e.get<std::string>(), e.get<std::string>());
        else if (e.is_object() && e.contains("file") && e["file"].is_string())
          add(e["file"].get<std::string>(), e.value("caption", e["file"].get<std::string>()));
      }
    }
  if (const json* site = Get(r, "site"))
    if (site->is_object() && site->contains("plan_image") && (*site)["plan_image"].is_string())
      listed.insert((*site)["plan_image"].get<std::string>());
  // Pictures in the directory that results.json does not list.
  std::vector<std::string> extra;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file(ec) && e.path().extension() == ".png" && !listed.count(name)) extra.push_back(name);
  }
  std::sort(extra.begin(), extra.end());
  for (const auto& f : extra) add(f, f);
  if (images.empty()) {
    h << "<p>Renders: " << kNa << ".</p>";
    return;
  }
  h << "<div class=\"imgs\">";
  for (const auto& [file, caption] : images) {
    h << "<figure>";
    const auto data = ReadBinary(dir + "/" + file);
    if (data && data->size() <= 16u << 20)
      h << "<img alt=\"" << Esc(caption) << "\" loading=\"lazy\" src=\"data:" << MimeOf(file) << ";base64,"
        << Base64(*data) << "\">";
    else
      h << "<p class=\"na\">" << (data ? "too large to embed" : "file missing") << "</p>";
    h << "<figcaption>" << Esc(caption) << (caption != file ? " <span class=\"k\">" + Esc(file) + "</span>" : "")
      << "</figcaption></figure>";
  }
  h << "</div>";
}

}  // namespace

std::string RenderReportHtml(const json& r, const std::string& dir, const std::string& source) {
  if (!r.is_object())
    throw std::runtime_error(source + ": expected a JSON object at the top level, got " + std::string(r.type_name()));
  try {
    const std::vector<Dot> dots = ReadDots(r);
    const std::vector<Group> groups = ReadGroups(r, dots);
    std::ostringstream h;
    const std::string scenario = Str(r, "scenario", "").value_or("run");
    h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
         "<meta name=\"viewport\" content=\"width=device-width,initial-scale=1\"><title>"
      << Esc(scenario) << " &#8212; waco report</title><style>" << kCss
      << ".okt{color:var(--ok)}.badt{color:var(--bad)}</style></head><body><main>";
    Header(h, r, dots);
    Accuracy(h, groups);
    ErrorPlots(h, groups);
    Dots(h, dots);
    Plan(h, r, dots, groups, dir);
    Figures(h, r);
    Tasks(h, r);
    Deviations(h, r);
    Events(h, r);
    Renders(h, r, dir);
    h << "<footer>Written by <code>waco report</code> from " << Esc(source)
      << ". Paper figures: &#8220;A Fully-Integrated Sensing and Control System for High-Accuracy Mobile Robotic "
         "Building Construction&#8221;, Table I and Sec. IV-C.</footer></main></body></html>\n";
    return h.str();
  } catch (const FieldError& e) {
    throw std::runtime_error(source + ": field '" + e.field + "': " + e.what());
  }
}

void WriteReport(const std::string& dir) {
  const std::string file = dir + "/results.json";
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file + ": cannot open (is " + dir + " a run directory?)");
  json r;
  try {
    r = json::parse(in);
  } catch (const json::exception& e) {
    throw std::runtime_error(file + ": not valid JSON: " + e.what());
  }
  common::WriteFileAtomic(dir + "/report.html", RenderReportHtml(r, dir, file));
}

}  // namespace waco::runner

#include "svg.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "text.hpp"
#include "waco/common/stats.hpp"

namespace waco::runner::report {

namespace {

// ---------------------------------------------------------------------------
// Axes: an axis maps data to pixels, linear or log10.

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

// A round step (1, 2, 2.5 or 5 times a power of ten) giving about n steps over range.
double NiceStep(double range, int n) {
  const double raw = range / std::max(1, n);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  return (f <= 1 ? 1 : f <= 2 ? 2 : f <= 2.5 ? 2.5 : f <= 5 ? 5 : 10) * mag;
}

// [0, hi] with hi a whole number of nice steps above max * 1.08 (head room).
double NiceTop(double max, int n) {
  const double step = NiceStep(max * 1.08, n);
  return std::ceil(max * 1.08 / step) * step;
}

std::vector<double> LogTicks(const Axis& a) {
  std::vector<double> t;
  for (double d = a.lo; d <= a.hi * 1.0001; d *= 10) t.push_back(d);
  if (t.size() >= 3) return t;
  std::vector<double> more;  // few decades: 1, 2, 5 of each
  for (double d : t)
    for (double m : {1.0, 2.0, 5.0})
      if (d * m <= a.hi * 1.0001) more.push_back(d * m);
  return more;
}

std::vector<double> Ticks(const Axis& a, int n = 5) {
  if (a.log) return LogTicks(a);
  std::vector<double> t;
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
    a.hi = NiceTop(mx, 5);
  }
  return a;
}

// ---------------------------------------------------------------------------
// Elements.

// SVG coordinates: one decimal.
std::string P(double v) { return Fmt(v, 1); }

std::string SvgOpen(double w, double h, const std::string& title) {
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 " << P(w) << " " << P(h) << "\" width=\"" << P(w)
    << "\" height=\"" << P(h) << "\" role=\"img\" aria-label=\"" << Esc(title) << "\"><title>" << Esc(title)
    << "</title>";
  return s.str();
}

// <line ATTRS x1 x2 y1 y2/>, `attrs` e.g. class="grid" or stroke="#...".
void Line(std::ostringstream& s, const std::string& attrs, double x1, double x2, double y1, double y2) {
  s << "<line " << attrs << " x1=\"" << P(x1) << "\" x2=\"" << P(x2) << "\" y1=\"" << P(y1) << "\" y2=\"" << P(y2)
    << "\"/>";
}

// <text class=CLS x y text-anchor=ANCHOR>escaped text</text>.
void Text(std::ostringstream& s, const char* cls, double x, double y, const char* anchor, const std::string& text) {
  s << "<text class=\"" << cls << "\" x=\"" << P(x) << "\" y=\"" << P(y) << "\" text-anchor=\"" << anchor << "\">"
    << Esc(text) << "</text>";
}

void PlotTitle(std::ostringstream& s, double x, const std::string& title) {
  s << "<text class=\"ptitle\" x=\"" << P(x) << "\" y=\"16\">" << Esc(title) << "</text>";
}

// Horizontal grid lines and labels of a y axis.
void YGrid(std::ostringstream& s, const Axis& y, double x0, double x1, const std::string& label) {
  for (double t : Ticks(y)) {
    const double py = y.Map(t);
    Line(s, "class=\"grid\"", x0, x1, py, py);
    Text(s, "tick", x0 - 5, py + 3.5, "end", TickLabel(t));
  }
  const double mid = (y.p0 + y.p1) / 2;
  s << "<text class=\"axl\" transform=\"translate(" << P(x0 - 38) << "," << P(mid) << ") rotate(-90)\" text-anchor=\"middle\">"
    << Esc(label) << (y.log ? " (log)" : "") << "</text>";
}

// Vertical grid lines and labels of an x axis (labels below y0).
void XGrid(std::ostringstream& s, const Axis& x, double y0, double y1, const std::string& label) {
  for (double t : Ticks(x)) {
    const double px = x.Map(t);
    Line(s, "class=\"grid\"", px, px, y0, y1);
    Text(s, "tick", px, y0 + 14, "middle", TickLabel(t));
  }
  Text(s, "axl", (x.p0 + x.p1) / 2, y0 + 30, "middle", label);
}

void Frame(std::ostringstream& s, double x0, double y0, double x1, double y1) {
  s << "<rect class=\"frame\" x=\"" << P(x0) << "\" y=\"" << P(y0) << "\" width=\"" << P(x1 - x0) << "\" height=\""
    << P(y1 - y0) << "\"/>";
}

// The "x,y x,y " of a polyline's points attribute; `to_px` maps data to pixels.
template <class ToPixels>
void Points(std::ostringstream& s, const std::vector<XyPoint>& xy, ToPixels to_px) {
  for (const auto& q : xy) {
    const XyPoint p = to_px(q);
    s << P(p.first) << "," << P(p.second) << " ";
  }
}

// ---------------------------------------------------------------------------
// Box plot.

// One series' box at centre cx: whiskers, box, median, jittered points, mean.
void Box(std::ostringstream& s, const Axis& y, double cx, const BoxSeries& bs) {
  const double bw = 30;  // box width
  const std::string stroke = "stroke=\"" + bs.colour + "\"";
  const double q1 = y.Map(common::Percentile(bs.values, 0.25)), q3 = y.Map(common::Percentile(bs.values, 0.75));
  const double med = y.Map(common::Median(bs.values));
  const double lo = y.Map(*std::min_element(bs.values.begin(), bs.values.end()));
  const double hi = y.Map(*std::max_element(bs.values.begin(), bs.values.end()));
  Line(s, stroke, cx, cx, lo, hi);
  for (double e : {lo, hi}) Line(s, stroke, cx - 8, cx + 8, e, e);
  s << "<rect x=\"" << P(cx - bw / 2) << "\" y=\"" << P(std::min(q1, q3)) << "\" width=\"" << P(bw)
    << "\" height=\"" << P(std::max(1.0, std::abs(q1 - q3))) << "\" fill=\"" << bs.colour
    << "\" fill-opacity=\".15\" " << stroke << "/>";
  Line(s, stroke + " stroke-width=\"2\"", cx - bw / 2, cx + bw / 2, med, med);
  for (std::size_t k = 0; k < bs.values.size(); ++k) {
    const double jitter = (static_cast<double>((k * 7) % 11) - 5.0) * 2.2;  // spreads equal values apart
    s << "<circle cx=\"" << P(cx + 24 + jitter * 0.5) << "\" cy=\"" << P(y.Map(bs.values[k]))
      << "\" r=\"2.4\" fill=\"" << bs.colour << "\" fill-opacity=\".7\"/>";
  }
  const double m = y.Map(common::Mean(bs.values));
  s << "<path d=\"M" << P(cx) << " " << P(m - 5) << "l5 5-5 5-5-5z\" fill=\"#fff\" stroke=\"#0f172a\"/>";
}

}  // namespace

std::string SeriesColour(std::size_t i) {
  static const char* const palette[] = {"#2563eb", "#ea580c", "#16a34a", "#9333ea",
                                        "#db2777", "#0891b2", "#ca8a04", "#4b5563"};
  return palette[i % (sizeof palette / sizeof palette[0])];
}

std::string BoxPlot(const std::string& title, const std::string& y_label, const std::vector<BoxSeries>& series) {
  const double l = 56, r = 12, t = 26, b = 40, slot = 82;  // margins and width per box
  const double w = std::max(250.0, l + r + slot * series.size()), h = 270;
  std::vector<double> all;
  for (const auto& bs : series) {
    all.insert(all.end(), bs.values.begin(), bs.values.end());
    if (bs.paper_mean) all.push_back(*bs.paper_mean);
  }
  const Axis y = ValueAxis(all, h - b, t);
  std::ostringstream s;
  s << SvgOpen(w, h, title);
  PlotTitle(s, l, title);
  YGrid(s, y, l, w - r, y_label);
  const double step = (w - l - r) / std::max<std::size_t>(1, series.size());
  for (std::size_t i = 0; i < series.size(); ++i) {
    const BoxSeries& bs = series[i];
    const double cx = l + step * (i + 0.5);
    Text(s, "tick", cx, h - b + 15, "middle", bs.label);
    Text(s, "note", cx, h - b + 28, "middle", "n=" + std::to_string(bs.values.size()));
    if (!bs.values.empty()) Box(s, y, cx, bs);
    else Text(s, "note", cx, (t + h - b) / 2, "middle", "no dots");
    if (bs.paper_mean) Line(s, "class=\"paper\"", cx - 26, cx + 26, y.Map(*bs.paper_mean), y.Map(*bs.paper_mean));
  }
  Frame(s, l, t, w - r, h - b);
  s << "</svg>";
  return s.str();
}

std::string ScatterPanel(const std::string& title, const std::vector<XyPoint>& points, const std::string& colour) {
  const double l = 50, r = 10, t = 26, b = 40, side = 170;  // margins and the square's side
  const double w = l + side + r, h = t + side + b;
  double m = 0.5;  // at least +-0.55 mm
  for (const auto& p : points) m = std::max({m, std::abs(p.first), std::abs(p.second)});
  const double step = NiceStep(2 * m * 1.1, 4);
  const double R = std::ceil(m * 1.1 / step) * step;
  const Axis x{-R, R, l, l + side, false}, y{-R, R, t + side, t, false};
  std::ostringstream s;
  s << SvgOpen(w, h, title);
  PlotTitle(s, l, title);
  YGrid(s, y, l, l + side, "vertical [mm]");
  XGrid(s, x, t + side, t, "lateral [mm]");
  Line(s, "class=\"zero\"", x.Map(0), x.Map(0), t, t + side);
  Line(s, "class=\"zero\"", l, l + side, y.Map(0), y.Map(0));
  std::vector<double> xs, ys;
  for (const auto& p : points) {
    s << "<circle cx=\"" << P(x.Map(p.first)) << "\" cy=\"" << P(y.Map(p.second)) << "\" r=\"3.2\" fill=\"" << colour
      << "\" fill-opacity=\".75\"/>";
    xs.push_back(p.first);
    ys.push_back(p.second);
  }
  if (points.empty()) {
    Text(s, "note", l + side / 2, t + side / 2, "middle", "no dots");
  } else {
    const double mx = x.Map(common::Mean(xs)), my = y.Map(common::Mean(ys));
    s << "<path d=\"M" << P(mx - 6) << " " << P(my) << "h12M" << P(mx) << " " << P(my - 6)
      << "v12\" stroke=\"#0f172a\" stroke-width=\"1.5\"/>";
  }
  Frame(s, l, t, l + side, t + side);
  s << "</svg>";
  return s.str();
}

std::string LinePlot(const LinePlotSpec& spec) {
  const double l = 60, r = 14, t = 26, b = 42, w = 520, h = 290;  // margins and size
  std::vector<double> ys, xs;
  auto collect = [&](const std::vector<XyPoint>& pts) {
    for (const auto& p : pts) {
      xs.push_back(p.first);
      ys.push_back(p.second);
    }
  };
  collect(spec.reference);
  for (const auto& ls : spec.series) collect(ls.xy);
  const Axis y = ValueAxis(ys, h - b, t);
  const Axis x{0, NiceTop(*std::max_element(xs.begin(), xs.end()), 6), l, w - r, false};
  auto map = [&](const XyPoint& p) { return XyPoint{x.Map(p.first), y.Map(p.second)}; };
  std::ostringstream s;
  s << SvgOpen(w, h, spec.aria_title);
  PlotTitle(s, l, spec.title);
  YGrid(s, y, l, w - r, spec.y_label);
  XGrid(s, x, h - b, t, spec.x_label);
  s << "<polyline class=\"paperline\" points=\"";
  Points(s, spec.reference, map);
  s << "\"/>";
  for (const auto& q : spec.reference) {
    const XyPoint p = map(q);
    s << "<rect x=\"" << P(p.first - 4) << "\" y=\"" << P(p.second - 4) << "\" width=\"8\" height=\"8\" fill=\"#0f172a\"/>";
  }
  for (const auto& mk : spec.markers) {
    Line(s, "class=\"zero\"", x.Map(mk.x), x.Map(mk.x), t + 16, h - b);
    Text(s, "loc", x.Map(mk.x), t + 13, "middle", mk.label);
  }
  for (const auto& ls : spec.series) {
    if (ls.xy.empty()) continue;
    s << "<polyline fill=\"none\" stroke=\"" << ls.colour << "\" stroke-width=\"1.5\" points=\"";
    Points(s, ls.xy, map);
    s << "\"/>";
    for (const auto& q : ls.xy) {
      const XyPoint p = map(q);
      s << "<circle cx=\"" << P(p.first) << "\" cy=\"" << P(p.second) << "\" r=\"4.5\" fill=\"" << ls.colour << "\"/>";
    }
  }
  Frame(s, l, t, w - r, h - b);
  s << "</svg>";
  return s.str();
}

// ---------------------------------------------------------------------------
// Bar chart.

namespace {

constexpr double kBarRowPx = 20, kBarPx = 12, kOverlayPx = 4;  // row pitch, bar and overlay thickness
constexpr double kBarAxisPx = 440;                              // length of the value axis
constexpr double kBarTopPx = 26, kBarBottomPx = 40;             // title above, axis labels below
constexpr double kTickCharPx = 6.0, kNoteCharPx = 5.4;          // mean glyph widths of the tick and note fonts
constexpr double kBarGapPx = 6, kMinLabelPx = 60, kMaxLabelPx = 260;
constexpr double kTextBaselinePx = 3.5;                         // centres a tick-sized text on its row
const char* const kBackdropOpacity = ".28";
const char* const kOverlayFill = "fill=\"#0f172a\" fill-opacity=\".7\"";

// A bar from x0 to x1 centred on cy; `fill` its fill attributes.
void Bar(std::ostringstream& s, double x0, double x1, double cy, double thickness, const std::string& fill) {
  s << "<rect x=\"" << P(x0) << "\" y=\"" << P(cy - thickness / 2) << "\" width=\"" << P(std::max(0.0, x1 - x0))
    << "\" height=\"" << P(thickness) << "\" " << fill << "/>";
}

double Extent(const BarRow& row) { return std::max({row.value, row.backdrop.value_or(0.0), row.overlay.value_or(0.0)}); }

// Width of the widest text of `rows` (label or value label), glyphs of `char_px`.
template <class TextOf>
double WidestPx(const std::vector<BarRow>& rows, double char_px, TextOf text) {
  std::size_t chars = 0;
  for (const auto& row : rows) chars = std::max(chars, text(row).size());
  return static_cast<double>(chars) * char_px;
}

void BarRowElements(std::ostringstream& s, const Axis& x, double cy, const BarRow& row) {
  s << "<g><title>" << Esc(row.tooltip.empty() ? row.label : row.tooltip) << "</title>";
  Text(s, "tick", x.p0 - kBarGapPx, cy + kTextBaselinePx, "end", row.label);
  if (row.backdrop)
    Bar(s, x.Map(0), x.Map(*row.backdrop), cy, kBarPx,
        "fill=\"" + row.colour + "\" fill-opacity=\"" + kBackdropOpacity + "\"");
  Bar(s, x.Map(0), x.Map(row.value), cy, kBarPx, "fill=\"" + row.colour + "\"");
  if (row.overlay) Bar(s, x.Map(0), x.Map(*row.overlay), cy, kOverlayPx, kOverlayFill);
  Text(s, "note", x.Map(Extent(row)) + kBarGapPx, cy + kTextBaselinePx, "start", row.value_label);
  s << "</g>";
}

}  // namespace

std::string BarChart(const BarChartSpec& spec) {
  const auto& rows = spec.rows;
  const double l = std::clamp(WidestPx(rows, kTickCharPx, [](const BarRow& b) { return b.label; }) + 2 * kBarGapPx,
                              kMinLabelPx, kMaxLabelPx);
  const double r = WidestPx(rows, kNoteCharPx, [](const BarRow& b) { return b.value_label; }) + 2 * kBarGapPx;
  const double plot_h = kBarRowPx * static_cast<double>(std::max<std::size_t>(1, rows.size()));
  const double w = l + kBarAxisPx + r, h = kBarTopPx + plot_h + kBarBottomPx;
  double top = 0;
  for (const auto& row : rows) top = std::max(top, Extent(row));
  const Axis x{0, NiceTop(top > 0 ? top : 1, 5), l, l + kBarAxisPx, false};
  std::ostringstream s;
  s << SvgOpen(w, h, spec.title);
  PlotTitle(s, l, spec.title);
  XGrid(s, x, kBarTopPx + plot_h, kBarTopPx, spec.x_label);
  for (std::size_t i = 0; i < rows.size(); ++i)
    BarRowElements(s, x, kBarTopPx + kBarRowPx * (static_cast<double>(i) + 0.5), rows[i]);
  if (rows.empty()) Text(s, "note", l + kBarAxisPx / 2, kBarTopPx + plot_h / 2 + kTextBaselinePx, "middle", spec.empty_note);
  Frame(s, l, kBarTopPx, l + kBarAxisPx, kBarTopPx + plot_h);
  s << "</svg>";
  return s.str();
}

// ---------------------------------------------------------------------------
// Plan view.

namespace {

// Metres to pixels on equal scales, y up; the picture fits kMaxW x kMaxH.
struct PlanScale {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;  // bounds [m]
  double m = 36, sc = 1, w = 0, h = 0;                      // margin [px], px per m, size [px]
  void Grow(double x, double y) {
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
  }
  void Fit() {
    const double pad_m = 0.6, max_w = 1060, max_h = 680;
    x0 -= pad_m, y0 -= pad_m, x1 += pad_m, y1 += pad_m;
    sc = std::min((max_w - 2 * m) / (x1 - x0), (max_h - 2 * m) / (y1 - y0));
    w = (x1 - x0) * sc + 2 * m;
    h = (y1 - y0) * sc + 2 * m;
  }
  double X(double x) const { return m + (x - x0) * sc; }
  double Y(double y) const { return h - m - (y - y0) * sc; }
};

PlanScale FitPlan(const std::vector<std::array<double, 4>>& walls, const std::vector<PlanPath>& paths,
                  const std::vector<PlanMarkGroup>& mark_groups) {
  PlanScale ps;
  for (const auto& w : walls) {
    ps.Grow(w[0], w[1]);
    ps.Grow(w[2], w[3]);
  }
  for (const auto& p : paths)
    for (const auto& q : p.xy_m) ps.Grow(q.first, q.second);
  for (const auto& g : mark_groups)
    for (const auto& mk : g.marks) ps.Grow(mk.x_m, mk.y_m);
  ps.Fit();
  return ps;
}

// Grid lines every nice step (about ten over the longer side), axis names.
void PlanGrid(std::ostringstream& s, const PlanScale& ps) {
  const double step = NiceStep(std::max(ps.x1 - ps.x0, ps.y1 - ps.y0), 10);
  for (double gx = std::ceil(ps.x0 / step) * step; gx <= ps.x1; gx += step) {
    Line(s, "class=\"grid\"", ps.X(gx), ps.X(gx), ps.m, ps.h - ps.m);
    Text(s, "tick", ps.X(gx), ps.h - ps.m + 14, "middle", TickLabel(gx));
  }
  for (double gy = std::ceil(ps.y0 / step) * step; gy <= ps.y1; gy += step) {
    Line(s, "class=\"grid\"", ps.m, ps.w - ps.m, ps.Y(gy), ps.Y(gy));
    Text(s, "tick", ps.m - 4, ps.Y(gy) + 3.5, "end", TickLabel(gy));
  }
  Text(s, "axl", ps.w - ps.m, ps.h - 6, "end", "x [m]");
  s << "<text class=\"axl\" x=\"6\" y=\"" << P(ps.m - 10) << "\">y [m]</text>";
}

void PlanPaths(std::ostringstream& s, const PlanScale& ps, const std::vector<PlanPath>& paths) {
  auto map = [&](const XyPoint& q) { return XyPoint{ps.X(q.first), ps.Y(q.second)}; };
  for (const auto& p : paths) {
    if (p.xy_m.empty()) continue;
    const std::string& c = p.colour;
    s << "<polyline fill=\"none\" stroke=\"" << c << "\" stroke-width=\"2\" stroke-opacity=\".85\" "
      << "stroke-linejoin=\"round\" points=\"";
    Points(s, p.xy_m, map);
    const XyPoint a = map(p.xy_m.front()), e = map(p.xy_m.back());
    s << "\"/><circle cx=\"" << P(a.first) << "\" cy=\"" << P(a.second) << "\" r=\"4\" fill=\"#fff\" stroke=\"" << c
      << "\" stroke-width=\"2\"/><circle cx=\"" << P(e.first) << "\" cy=\"" << P(e.second) << "\" r=\"4\" fill=\""
      << c << "\"/>";
  }
}

void PlanMarks(std::ostringstream& s, const PlanScale& ps, const std::vector<PlanMarkGroup>& mark_groups) {
  for (const auto& g : mark_groups) {
    std::vector<double> xs, ys;  // pixels
    for (const auto& mk : g.marks) {
      const double px = ps.X(mk.x_m), py = ps.Y(mk.y_m);
      s << "<rect x=\"" << P(px - 3) << "\" y=\"" << P(py - 3) << "\" width=\"6\" height=\"6\" class=\""
        << (mk.ok ? "dotok" : "dotbad") << "\" transform=\"rotate(45 " << P(px) << " " << P(py) << ")\"/>";
      xs.push_back(px);
      ys.push_back(py);
    }
    if (!g.marks.empty())
      s << "<text class=\"loc\" x=\"" << P(common::Mean(xs) + 9) << "\" y=\"" << P(common::Mean(ys) - 9) << "\">"
        << Esc(g.label) << "</text>";
  }
}

}  // namespace

std::string PlanPlot(const std::string& title, const std::vector<std::array<double, 4>>& walls_m,
                     const std::vector<PlanPath>& paths, const std::vector<PlanMarkGroup>& mark_groups) {
  const PlanScale ps = FitPlan(walls_m, paths, mark_groups);
  std::ostringstream s;
  s << SvgOpen(ps.w, ps.h, title);
  PlanGrid(s, ps);
  for (const auto& wl : walls_m)
    s << "<line class=\"wall\" x1=\"" << P(ps.X(wl[0])) << "\" y1=\"" << P(ps.Y(wl[1])) << "\" x2=\"" << P(ps.X(wl[2]))
      << "\" y2=\"" << P(ps.Y(wl[3])) << "\"/>";
  PlanPaths(s, ps, paths);
  PlanMarks(s, ps, mark_groups);
  s << "</svg>";
  return s.str();
}

}  // namespace waco::runner::report

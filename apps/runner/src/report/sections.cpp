#include "sections.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <set>

#include "svg.hpp"
#include "text.hpp"
#include "waco/common/base64.hpp"
#include "waco/common/stats.hpp"
#include "waco/runner/input_file.hpp"
#include "waco/runner/report.hpp"

namespace waco::runner::report {

using nlohmann::json;

namespace {

// ---------------------------------------------------------------------------
// Shared pieces.

const char* const kNa = "<span class=\"na\">not in this run</span>";
const char* const kDash = "&#8212;";  // an empty table cell
constexpr std::size_t kMaxEmbeddedBytes = 16u << 20;  // one picture; the renders are < 1 MB

std::string NaOr(const std::optional<double>& v, int decimals, const std::string& unit = "") {
  return v ? Fmt(*v, decimals) + unit : std::string(kNa);
}

// Status words: pass, neutral, warn or fail colour.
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

// A legend's colour sample (class "sw"); `style` adds to its colour, e.g. "height:4px".
std::string Swatch(const std::string& colour, const std::string& style = "") {
  return "<span class=\"sw\" style=\"background:" + colour + (style.empty() ? "" : ";" + style) + "\"></span>";
}

std::string GroupTitle(const std::string& g) { return g.empty() ? "all dots" : g; }

const PaperLocation* Paper(const std::string& location) {
  for (const auto& p : PaperTableI())
    if (location == p.location) return &p;
  return nullptr;
}

// A picture results.json names, read from the run directory, or why it is left
// out of the page (`refused`).
struct PictureFile {
  std::string png, refused;
};

// Only a PNG file inside the run directory `dir` is read: `file` is relative,
// without "..", resolves (symlinks followed) inside `dir`, ends in .png, is a
// regular file of at most kMaxEmbeddedBytes and starts with the PNG signature.
PictureFile ReadPicture(const std::string& dir, const std::string& file) {
  namespace fs = std::filesystem;
  const fs::path name(file);
  if (name.empty()) return {"", "no file name"};
  if (name.has_root_path()) return {"", "an absolute path (pictures are named relative to the run directory)"};
  for (const auto& part : name)
    if (part == "..") return {"", "a .. component (pictures stay inside the run directory)"};
  std::string ext = name.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext != ".png") return {"", "not a .png file"};
  std::error_code ec;
  const fs::path root = fs::weakly_canonical(dir, ec);
  const fs::path full = ec ? fs::path() : fs::weakly_canonical(root / name, ec);
  if (ec) return {"", "cannot resolve the path: " + ec.message()};
  const fs::path inside = full.lexically_relative(root);
  if (inside.empty() || *inside.begin() == "..") return {"", "resolves outside the run directory"};
  if (!fs::exists(full, ec)) return {"", "file missing"};
  PictureFile p;
  try {
    p.png = ReadInputFile(full.string(), kMaxEmbeddedBytes);
  } catch (const InputFileError& e) {
    return {"", e.reason};
  }
  static const std::string kPngSignature("\x89PNG\r\n\x1a\n", 8);
  if (p.png.compare(0, kPngSignature.size(), kPngSignature) != 0) return {"", "no PNG signature"};
  return p;
}

std::string PngDataUri(const std::string& png) { return "data:image/png;base64," + common::Base64(png); }

// A picture left out of the page, the entry named with the reason.
std::string LeftOut(const std::string& file, const std::string& why) {
  return "<span class=\"na\">" + Esc(file) + " left out: " + Esc(why) + "</span>";
}

// The site's plan picture as a figure, or a note saying why it is not shown.
std::string PlanImageFigure(const std::string& dir, const std::string& file) {
  const PictureFile p = ReadPicture(dir, file);
  if (!p.refused.empty()) return "<p>Plan image: " + LeftOut(file, p.refused) + "</p>";
  return "<figure><img alt=\"plan view\" src=\"" + PngDataUri(p.png) + "\"><figcaption>" + Esc(file) +
         "</figcaption></figure>";
}

// ---------------------------------------------------------------------------
// Accuracy.

void PaperTable(std::ostringstream& h) {
  h << "<div class=\"card\"><h3>Paper, Table I: mean positioning errors</h3><table><thead><tr><th></th>";
  for (const auto& p : PaperTableI()) h << "<th class=\"n\">" << p.location << "</th>";
  h << "</tr></thead><tbody><tr><th>Mean absolute error [mm]</th>";
  for (const auto& p : PaperTableI()) h << "<td class=\"n\">" << Fmt(p.mean_abs_error_mm, 1) << "</td>";
  h << "</tr><tr><th>Mean relative error [mm]</th>";
  for (const auto& p : PaperTableI()) h << "<td class=\"n\">" << Fmt(p.mean_rel_error_mm, 1) << "</td>";
  h << "</tr><tr><th>Lateral reference distance [m]</th>";
  for (const auto& p : PaperTableI()) h << "<td class=\"n\">" << Fmt(p.lateral_reference_distance_m, 1) << "</td>";
  h << "</tr></tbody></table><p class=\"legend\">3&#215;3 dot pattern per location; reference<br>distances from the "
       "discussion in Sec. IV-C.</p></div>";
}

// Location names along the top of the distance plot, once per distance (cm).
std::vector<XMarker> DistanceMarkers(const std::vector<PaperLocation>& paper, const std::vector<Group>& groups) {
  std::map<long, std::set<std::string>> names;
  for (const auto& p : paper) names[std::lround(p.lateral_reference_distance_m * 100)].insert(p.location);
  for (const auto& g : groups)
    for (const auto& loc : g.locations)
      if (loc.ref_m && loc.mean_abs_mm) names[std::lround(*loc.ref_m * 100)].insert(loc.location);
  std::vector<XMarker> markers;
  for (const auto& [d, set] : names) {
    std::string label;
    for (const auto& n : set) label += (label.empty() ? "" : ",") + n;
    markers.push_back({d / 100.0, label});
  }
  return markers;
}

// Mean absolute error against the lateral reference distance: the paper's three
// locations beside the twin's, per group.
std::string DistancePlot(const std::vector<Group>& groups) {
  LinePlotSpec spec;
  spec.aria_title = "Mean absolute error against lateral reference distance";
  spec.title = "Mean absolute error vs. lateral reference distance";
  spec.x_label = "lateral HAL reference distance [m]";
  spec.y_label = "mean abs. error [mm]";
  std::vector<PaperLocation> paper = PaperTableI();
  std::sort(paper.begin(), paper.end(), [](const PaperLocation& a, const PaperLocation& b) {
    return a.lateral_reference_distance_m < b.lateral_reference_distance_m;
  });
  for (const auto& p : paper) spec.reference.push_back({p.lateral_reference_distance_m, p.mean_abs_error_mm});
  spec.markers = DistanceMarkers(paper, groups);
  for (std::size_t gi = 0; gi < groups.size(); ++gi) {
    LineSeries ls{{}, SeriesColour(gi)};
    for (const auto& loc : groups[gi].locations)
      if (loc.ref_m && loc.mean_abs_mm) ls.xy.push_back({*loc.ref_m, *loc.mean_abs_mm});
    std::sort(ls.xy.begin(), ls.xy.end(), [](const XyPoint& a, const XyPoint& b) { return a.first < b.first; });
    spec.series.push_back(ls);
  }
  return LinePlot(spec);
}

void DistanceCard(std::ostringstream& h, const std::vector<Group>& groups) {
  h << "<div class=\"card\">" << DistancePlot(groups) << "<p class=\"legend\"><span style=\"color:#0f172a\">&#9632;</span> "
    << "paper (Table I)";
  for (std::size_t gi = 0; gi < groups.size(); ++gi)
    h << " &#160; <span style=\"color:" << SeriesColour(gi) << "\">&#9679;</span> twin: " << Esc(GroupTitle(groups[gi].name));
  h << "</p></div>";
}

// A twin figure in bold; small errors get one more digit.
std::string TwinCell(const std::optional<double>& v, int decimals) {
  return "<td class=\"n\">" +
         (v ? "<b>" + Fmt(*v, std::abs(*v) < 1 ? decimals + 1 : decimals) + "</b>" : std::string(kNa)) + "</td>";
}

std::string PaperCell(const PaperLocation* p, double v) {
  return "<td class=\"n paper\">" + (p ? Fmt(v, 1) : std::string(kDash)) + "</td>";
}

void TwinTable(std::ostringstream& h, const Group& g) {
  h << "<div class=\"card\"><h3>Twin: " << Esc(GroupTitle(g.name)) << "</h3>";
  h << "<table><thead><tr><th rowspan=\"2\">Location</th><th rowspan=\"2\" class=\"n\">Dots</th>"
       "<th colspan=\"2\" class=\"n\">Lateral ref. distance [m]</th><th colspan=\"2\" class=\"n\">Mean abs. error [mm]</th>"
       "<th colspan=\"2\" class=\"n\">Mean rel. error [mm]</th></tr><tr>";
  for (int i = 0; i < 3; ++i) h << "<th class=\"n\">twin</th><th class=\"n\">paper</th>";
  h << "</tr></thead><tbody>";
  for (const auto& l : g.locations) {
    const PaperLocation* p = Paper(l.location);
    h << "<tr><td>" << Esc(l.location.empty() ? "(none)" : l.location) << "</td><td class=\"n\">" << l.dots << "</td>"
      << TwinCell(l.ref_m, 1) << PaperCell(p, p ? p->lateral_reference_distance_m : 0) << TwinCell(l.mean_abs_mm, 1)
      << PaperCell(p, p ? p->mean_abs_error_mm : 0) << TwinCell(l.mean_rel_mm, 1)
      << PaperCell(p, p ? p->mean_rel_error_mm : 0) << "</tr>";
  }
  h << "</tbody></table>";
  if (g.grows)
    h << "<p class=\"legend\">Absolute error grows with the lateral reference distance: "
      << (*g.grows ? "<span class=\"badge ok\">yes</span>" : "<span class=\"badge warn\">no</span>")
      << " (paper: yes, A &lt; C &lt; B)</p>";
  h << "</div>";
}

}  // namespace

// ---------------------------------------------------------------------------
// Header, accuracy, distributions, dots.

void Header(std::ostringstream& h, const RunInfo& info, const std::vector<Dot>& dots) {
  h << "<header><h1>" << Esc(info.scenario.value_or("unnamed scenario")) << "</h1>"
    << (info.status ? Badge(*info.status) : std::string("<span class=\"badge neutral\">status not in this run</span>"))
    << "</header>";
  std::string sub = "Waco twin run report";
  if (info.scenario_file) sub += " &#183; " + Esc(*info.scenario_file);
  if (info.build_git) sub += " &#183; build " + Esc(*info.build_git);
  h << "<div class=\"sub\">" << sub << "</div>";
  h << "<div class=\"meta\">";
  auto cell = [&](const std::string& label, const std::string& value) {
    h << "<div><span>" << label << "</span><b>" << value << "</b></div>";
  };
  cell("Seed", info.seed ? Esc(*info.seed) : kNa);
  cell("Simulated", NaOr(info.sim_time_s, 1, " s"));
  cell("Wall time", NaOr(info.wall_time_s, 1, " s"));
  cell("Real-time factor", NaOr(info.real_time_factor, 1, "&#215;"));
  if (!dots.empty()) {
    const auto placed =
        static_cast<std::size_t>(std::count_if(dots.begin(), dots.end(), [](const Dot& d) { return d.placed(); }));
    h << "<div><span>Dots placed</span><b class=\"" << (placed == dots.size() ? "okt" : "badt")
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
  h << "<h2 id=\"accuracy\">Positioning accuracy vs. the paper (Table I)</h2><div class=\"row\">";
  PaperTable(h);
  bool any = false;
  for (const auto& g : groups)
    for (const auto& l : g.locations) any |= l.mean_abs_mm.has_value();
  if (any) DistanceCard(h, groups);
  h << "</div>";
  if (groups.empty()) {
    h << "<p>Twin figures: " << kNa << " (no dots, no summary).</p>";
    return;
  }
  for (const auto& g : groups) TwinTable(h, g);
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
      const std::string c = SeriesColour(i);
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
      h << ScatterPanel("Location " + l.location + " (n=" + std::to_string(l.lat_vert.size()) + ")", l.lat_vert,
                        SeriesColour(i));
    }
    h << "</div></div>";
  }
}

void DotTable(std::ostringstream& h, const std::vector<Dot>& dots) {
  if (dots.empty()) return;
  h << "<details" << (dots.size() <= 30 ? " open" : "") << "><summary>All " << dots.size()
    << " dots</summary><div class=\"card\"><table><thead><tr><th>Dot</th><th>Group</th><th>Loc.</th>"
       "<th class=\"n\">abs [mm]</th><th class=\"n\">lateral [mm]</th><th class=\"n\">vertical [mm]</th>"
       "<th class=\"n\">normal [mm]</th><th>Result</th></tr></thead><tbody>";
  auto n = [](const std::optional<double>& v) { return "<td class=\"n\">" + (v ? Fmt(*v, 2) : kDash) + "</td>"; };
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

// ---------------------------------------------------------------------------
// Plan view.

namespace {

// Locations in the order of the groups' tables, then any other dot's.
std::vector<std::string> PlanLocations(const std::vector<Group>& groups, const std::vector<Dot>& dots) {
  std::set<std::string> seen;
  std::vector<std::string> locations;
  for (const auto& g : groups)
    for (const auto& l : g.locations)
      if (seen.insert(l.location).second) locations.push_back(l.location);
  for (const auto& d : dots)
    if (seen.insert(d.location).second) locations.push_back(d.location);
  return locations;
}

// The commanded dots per location, green when placed.
std::vector<PlanMarkGroup> DotMarks(const std::vector<Group>& groups, const std::vector<Dot>& dots) {
  std::vector<PlanMarkGroup> marks;
  for (const auto& loc : PlanLocations(groups, dots)) {
    PlanMarkGroup g{loc, {}};
    for (const auto& d : dots)
      if (d.location == loc && d.commanded_xy) g.marks.push_back({d.commanded_xy->first, d.commanded_xy->second, d.placed()});
    marks.push_back(g);
  }
  return marks;
}

void PlanLegend(std::ostringstream& h, const RunResults& r) {
  h << "<p class=\"legend\">";
  if (!r.site.walls.empty()) h << Swatch("#334155", "height:4px") << "walls";
  else h << "walls: " << kNa;
  for (std::size_t i = 0; i < r.paths.size(); ++i)
    h << Swatch(SeriesColour(i)) << Esc(r.paths[i].label) << " ("
      << r.paths[i].xy.size() << " points)";
  if (r.paths.empty()) h << " &#183; robot paths: " << kNa;
  h << " &#183; &#9675; start, &#9679; end &#183; <span style=\"color:#15803d\">&#9670;</span> commanded dot "
       "(placed), <span style=\"color:#b91c1c\">&#9670;</span> not placed</p>";
}

}  // namespace

void Plan(std::ostringstream& h, const RunResults& r, const std::string& dir) {
  h << "<h2 id=\"plan\">Plan view</h2>";
  const std::optional<std::string>& plan_image = r.site.plan_image;
  const bool any_dot_xy = std::any_of(r.dots.begin(), r.dots.end(), [](const Dot& d) { return d.commanded_xy.has_value(); });
  if (r.site.walls.empty() && r.paths.empty() && !any_dot_xy) {  // nothing to draw: the picture, if any
    if (!plan_image) h << "<p>Site, paths and task locations: " << kNa << ".</p>";
    else h << PlanImageFigure(dir, *plan_image);
    return;
  }
  std::vector<PlanPath> paths;
  for (std::size_t i = 0; i < r.paths.size(); ++i) paths.push_back({r.paths[i].xy, SeriesColour(i)});
  h << "<div class=\"card\">" << PlanPlot("Plan view of the site", r.site.walls, paths, DotMarks(r.groups, r.dots));
  PlanLegend(h, r);
  h << "</div>";
  if (plan_image) h << PlanImageFigure(dir, *plan_image);
}

// ---------------------------------------------------------------------------
// Figures: nested JSON flattened into key-value rows, statistics on one line.

namespace {

struct Row {
  std::string key, value, cls;
};

// "planning_time_ms" -> ("planning time", " ms").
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

// "median 5 · p95 8 · max 9 ms (n=40)".
std::string StatsText(const json& v, const std::string& unit) {
  std::ostringstream s;
  const char* sep = "";
  for (const char* f : {"median", "p95", "p99", "max"})
    if (v.contains(f) && v[f].is_number()) {
      s << sep << "<span class=\"k\">" << f << "</span> " << FmtAuto(v[f].get<double>());
      sep = " &#183; ";
    }
  s << Esc(unit);
  if (v.contains("count") && v["count"].is_number()) s << " <span class=\"k\">(n=" << v["count"].get<double>() << ")</span>";
  return s.str();
}

// "[1, 2, 3, …]": at most six entries.
std::string ListText(const json& v, const std::string& unit) {
  std::string s = "[";
  for (std::size_t i = 0; i < std::min<std::size_t>(v.size(), 6); ++i) s += (i ? ", " : "") + ScalarText(v[i], "");
  s += v.size() > 6 ? ", &#8230;]" : "]";
  return s + Esc(unit);
}

// Counts of things that went wrong, marked when not zero.
bool IsBadCount(const std::string& key, const json& v) {
  return v.is_number() && v.get<double>() > 0 &&
         (key.find("collision") != std::string::npos || key.find("violation") != std::string::npos ||
          key == "failed" || key == "dropouts_failed");
}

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

// Objects and lists of objects nest up to three levels, the first eight entries of a list.
void Flatten(const json& j, const std::string& prefix, std::vector<Row>& rows, int depth = 0) {
  constexpr int kMaxDepth = 3;
  constexpr std::size_t kMaxListed = 8;
  for (const auto& it : Ordered(j)) {
    const auto [name, unit] = PrettyKey(it.key());
    const std::string key = prefix.empty() ? name : prefix + " \xC2\xB7 " + name;
    const json& v = it.value();
    const std::string cls = IsBadCount(it.key(), v) ? "bad" : "";
    if (IsStats(v)) {
      rows.push_back({key, StatsText(v, unit), cls});
    } else if (v.is_object() && depth < kMaxDepth) {
      Flatten(v, key, rows, depth + 1);
    } else if (v.is_array() && !v.empty() && v[0].is_object() && depth < kMaxDepth) {
      for (std::size_t i = 0; i < std::min(v.size(), kMaxListed); ++i)
        Flatten(v[i], key + " " + std::to_string(i + 1), rows, depth + 1);
      if (v.size() > kMaxListed) rows.push_back({key, std::to_string(v.size() - kMaxListed) + " more not shown", ""});
    } else if (v.is_array()) {
      rows.push_back({key, ListText(v, unit), cls});
    } else {
      rows.push_back({key, ScalarText(v, unit), cls});
    }
  }
}

std::string FiguresCard(const json& j, const std::string& title) {
  std::ostringstream s;
  s << "<div class=\"card\"><h3>" << Esc(title) << "</h3>";
  if (j.empty()) {
    s << "<p>" << kNa << "</p></div>";
    return s.str();
  }
  std::vector<Row> rows;
  Flatten(j, "", rows);
  s << "<table class=\"kv\">";
  for (const auto& row : rows)
    s << "<tr" << (row.cls.empty() ? "" : " class=\"" + row.cls + "\"") << "><th>" << Esc(row.key) << "</th><td>"
      << row.value << "</td></tr>";
  s << "</table></div>";
  return s.str();
}

}  // namespace

void Figures(std::ostringstream& h, const RunResults& r) {
  h << "<h2 id=\"figures\">Navigation, MPC and estimator</h2><div class=\"cols\">"
    << FiguresCard(r.navigation, "Navigation") << FiguresCard(r.mpc, "Whole-body MPC")
    << FiguresCard(r.estimator, "State estimator") << "</div>";
  if (r.realtime.is_null() && r.device_stop.is_null()) return;
  h << "<h2 id=\"realtime\">Over the wire (" << Esc(r.info.robot.value_or("?")) << ")</h2><div class=\"cols\">"
    << FiguresCard(r.realtime, "Real-time executor and links");
  if (!r.device_stop.is_null()) h << FiguresCard(r.device_stop, "Device stop");
  h << "</div>";
}

// ---------------------------------------------------------------------------
// Profile: every time in ms per simulated second.

namespace {

constexpr double kPercent = 100.0;
constexpr double kOverheadBudget = 0.01;   // the profile is to cost under 1% of the run's wall time (issue #27)
constexpr int kMsSignificantDigits = 3, kMsMaxDecimals = 3;
constexpr double kNestedTolerance = 1.005;  // wall above self by more than this factor: nested sections inside
const char* const kThreadSwatchStyle = "height:10px";
constexpr std::size_t kCriticalPartsShown = 8;  // the rest of the critical path's parts as one row

// About three significant digits, at most three decimals: 51.3, 2.30, 0.025.
std::string Ms(double v) {
  if (!std::isfinite(v) || v == 0) return Fmt(v, 0);
  const int magnitude = static_cast<int>(std::floor(std::log10(std::abs(v))));
  return Fmt(v, std::clamp(kMsSignificantDigits - 1 - magnitude, 0, kMsMaxDecimals));
}

std::string MsCell(const std::optional<double>& v) { return "<td class=\"n\">" + (v ? Ms(*v) : kDash) + "</td>"; }

// One colour per thread: the critical path's first, then the threads' order,
// then any thread only a component names.
std::map<std::string, std::string> ThreadColours(const RunProfile& p) {
  std::vector<std::string> names;
  auto add = [&](const std::string& n) {
    if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
  };
  if (p.critical_path) add(p.critical_path->thread);
  for (const auto& t : p.threads) add(t.name);
  for (const auto& c : p.components) add(c.thread);
  std::map<std::string, std::string> colours;
  for (std::size_t i = 0; i < names.size(); ++i) colours[names[i]] = SeriesColour(i);
  return colours;
}

bool Nested(const ProfileComponent& c) {
  return c.wall_ms && c.self_wall_ms && *c.wall_ms > *c.self_wall_ms * kNestedTolerance;
}

// Solid: self wall time; light behind it: inclusive wall time; dark line: CPU time.
BarRow ComponentBar(const ProfileComponent& c, const std::map<std::string, std::string>& colours) {
  BarRow row;
  row.label = c.name;
  row.colour = colours.at(c.thread);
  row.value = c.self_wall_ms.value_or(c.wall_ms.value_or(0.0));
  row.backdrop = c.wall_ms;
  row.overlay = c.cpu_ms;
  row.value_label = Ms(row.value) + (Nested(c) ? " (incl. " + Ms(*c.wall_ms) + ")" : "") +
                    (c.cpu_ms ? " \xC2\xB7 CPU " + Ms(*c.cpu_ms) : "");
  row.tooltip = c.name + " on " + c.thread + (c.calls ? ": " + FmtAuto(*c.calls) + " calls" : "") +
                (c.mean_wall_us ? ", mean " + FmtAuto(*c.mean_wall_us) + " \xC2\xB5s" : "");
  return row;
}

void ProfileChart(std::ostringstream& h, const RunProfile& p, const std::map<std::string, std::string>& colours) {
  BarChartSpec spec;
  spec.title = "Time per simulated second, by component";
  spec.x_label = "ms per simulated second";
  spec.empty_note = "no component was timed";
  for (const auto& c : p.components) spec.rows.push_back(ComponentBar(c, colours));
  h << "<div class=\"card\">" << BarChart(spec) << "<p class=\"legend\">Threads:";
  for (const auto& [thread, colour] : colours) h << Swatch(colour, kThreadSwatchStyle) << Esc(thread);
  h << "</p><p class=\"legend\">Sorted by wall time. Solid bar: the component's own (self) wall time, less the "
       "sections nested in it, so the solid bars of one thread add up to its time in sections; light bar: wall "
       "time including nested sections (shown as &#8220;incl.&#8221;); dark line: CPU time, including nested "
       "sections"
    << (p.cpu_sample_every ? ", sampled on one pass in " + FmtAuto(*p.cpu_sample_every) : std::string()) << ".</p></div>";
}

void ThreadTable(std::ostringstream& h, const RunProfile& p, const std::map<std::string, std::string>& colours) {
  h << "<div class=\"card\"><h3>Threads</h3><table><thead><tr><th>Thread</th><th class=\"n\">CPU [ms/s]</th>"
       "<th class=\"n\">in sections [ms/s]</th></tr></thead><tbody>";
  double cpu_total = 0;
  for (const auto& t : p.threads) {
    cpu_total += t.cpu_ms.value_or(0.0);
    h << "<tr><td class=\"nw\">" << Swatch(colours.at(t.name), kThreadSwatchStyle) << Esc(t.name) << "</td>"
      << MsCell(t.cpu_ms) << MsCell(t.in_sections_ms) << "</tr>";
  }
  if (p.threads.empty()) h << "<tr><td colspan=\"3\">" << kNa << "</td></tr>";
  else h << "<tr><th>all threads</th><th class=\"n\">" << Ms(cpu_total) << "</th><th></th></tr>";
  h << "</tbody></table></div>";
}

void CriticalPathCard(std::ostringstream& h, const std::optional<CriticalPath>& cp) {
  if (!cp) {
    h << "<div class=\"card\"><h3>Critical path</h3><p>" << kNa << " (no thread owned simulated time)</p></div>";
    return;
  }
  h << "<div class=\"card\"><h3>Critical path: the " << Esc(cp->thread) << " thread</h3><table class=\"kv\">";
  auto kv = [&](const char* key, const std::optional<double>& v) {
    h << "<tr><th>" << key << " [ms/s]</th>" << MsCell(v) << "</tr>";
  };
  kv("wall time", cp->wall_ms);
  kv("in sections", cp->in_sections_ms);
  kv("waiting (wait.*)", cp->waiting_ms);
  kv("outside sections", cp->outside_sections_ms);
  h << "</table><table><thead><tr><th>Part</th><th class=\"n\">self [ms/s]</th><th class=\"n\">of wall</th>"
       "</tr></thead><tbody>";
  auto share = [&](const std::optional<double>& ms) {
    return "<td class=\"n\">" +
           (ms && cp->wall_ms && *cp->wall_ms > 0 ? Fmt(kPercent * *ms / *cp->wall_ms, 1) + "%" : kDash) + "</td>";
  };
  double rest_ms = 0;
  for (std::size_t i = 0; i < cp->parts.size(); ++i) {
    const CriticalPathPart& part = cp->parts[i];
    if (i < kCriticalPartsShown)
      h << "<tr><td>" << Esc(part.component) << "</td>" << MsCell(part.self_wall_ms) << share(part.self_wall_ms) << "</tr>";
    else
      rest_ms += part.self_wall_ms.value_or(0.0);
  }
  if (cp->parts.size() > kCriticalPartsShown)
    h << "<tr><td class=\"k\">" << cp->parts.size() - kCriticalPartsShown << " more</td>" << MsCell(rest_ms)
      << share(rest_ms) << "</tr>";
  h << "</tbody></table></div>";
}

// The real-time factor of the profiled span, else the run's; the profile's own cost.
void ProfileCostCard(std::ostringstream& h, const RunProfile& p, const RunInfo& info) {
  std::optional<double> rtf = info.real_time_factor;
  if (p.sim_time_s && p.wall_time_s && *p.wall_time_s > 0) rtf = *p.sim_time_s / *p.wall_time_s;
  const bool over = p.overhead_share && *p.overhead_share > kOverheadBudget;
  h << "<div class=\"card\"><h3>Run and the profile's cost</h3><table class=\"kv\"><tr><th>real-time factor</th><td>"
    << NaOr(rtf, 1, "&#215;") << "</td></tr><tr><th>simulated</th><td>" << NaOr(p.sim_time_s, 1, " s")
    << "</td></tr><tr><th>wall time</th><td>" << NaOr(p.wall_time_s, 1, " s") << "</td></tr><tr"
    << (over ? " class=\"bad\"" : "") << "><th>profile overhead (of wall time)</th><td>"
    << (p.overhead_share ? Fmt(kPercent * *p.overhead_share, 2) + "%" : std::string(kNa)) << "</td></tr>"
    << "<tr><th>profile overhead, estimated</th><td>" << NaOr(p.overhead_ms, 1, " ms") << "</td></tr>"
    << "<tr><th>scopes timed</th><td>" << (p.overhead_scopes ? FmtAuto(*p.overhead_scopes) : kNa)
    << "</td></tr></table>"
    << (over ? "<p class=\"legend\">Above the budget of " + Fmt(kPercent * kOverheadBudget, 0) + "% (issue #27).</p>"
             : std::string())
    << "</div>";
}

void ComponentTable(std::ostringstream& h, const RunProfile& p) {
  h << "<details><summary>All " << p.components.size() << " components</summary><div class=\"card\"><table><thead>"
       "<tr><th>Component</th><th>Thread</th><th class=\"n\">calls</th><th class=\"n\">mean [&#181;s]</th>"
       "<th class=\"n\">self [ms/s]</th><th class=\"n\">wall [ms/s]</th><th class=\"n\">CPU [ms/s]</th></tr>"
       "</thead><tbody>";
  for (const auto& c : p.components)
    h << "<tr><td>" << Esc(c.name) << "</td><td>" << Esc(c.thread) << "</td><td class=\"n\">"
      << (c.calls ? FmtAuto(*c.calls) : kDash) << "</td>" << MsCell(c.mean_wall_us) << MsCell(c.self_wall_ms)
      << MsCell(c.wall_ms) << MsCell(c.cpu_ms) << "</tr>";
  h << "</tbody></table></div></details>";
}

}  // namespace

void Profile(std::ostringstream& h, const RunResults& r) {
  if (!r.profile) return;
  const RunProfile& p = *r.profile;
  h << "<h2 id=\"profile\">Profile</h2>";
  if (p.enabled && !*p.enabled) {
    h << "<p>The profile was switched off for this run (profile.enabled: false).</p>";
    return;
  }
  const auto colours = ThreadColours(p);
  ProfileChart(h, p, colours);
  h << "<div class=\"row\">";
  ThreadTable(h, p, colours);
  CriticalPathCard(h, p.critical_path);
  ProfileCostCard(h, p, r.info);
  h << "</div>";
  if (!p.components.empty()) ComponentTable(h, p);
}

// ---------------------------------------------------------------------------
// Tasks, stations, HAL's surface offsets, events.

namespace {

std::string RowOpen(const std::string& state) { return StatusClass(state) == "bad" ? "<tr class=\"fail\">" : "<tr>"; }

void TaskTable(std::ostringstream& h, const std::vector<TaskRow>& tasks) {
  h << "<div class=\"card\"><table><thead><tr><th>Task</th><th>Type</th><th>Status</th><th>Loc.</th><th>Group</th>"
       "<th class=\"n\">start [s]</th><th class=\"n\">end [s]</th><th class=\"n\">reach error [mm]</th><th>HAL</th>"
       "<th>Reason</th></tr></thead><tbody>";
  auto num = [](const std::optional<double>& v, double k) {
    return "<td class=\"n\">" + (v ? Fmt(*v * k, 1) : kDash) + "</td>";
  };
  for (const TaskRow& t : tasks) {
    std::string hal = kDash;
    if (t.hal)
      hal = (t.hal->status ? Badge(*t.hal->status) : "") +
            (t.hal->final_error_m ? " " + Fmt(*t.hal->final_error_m * 1000, 1) + " mm" : "");
    h << RowOpen(t.state) << "<td>" << Esc(t.id) << "</td><td>" << Esc(t.type) << "</td><td>" << Badge(t.state)
      << "</td><td>" << Esc(t.location) << "</td><td>" << Esc(t.group) << "</td>" << num(t.t_start_s, 1)
      << num(t.t_end_s, 1) << num(t.reach_error_m, 1000) << "<td class=\"nw\">" << hal << "</td><td>"
      << Esc(t.reason) << "</td></tr>";
  }
  h << "</tbody></table></div>";
}

// HAL's cells of a station row: status, correction, error after, beams used, outliers.
std::array<std::string, 5> StationHalCells(const std::optional<HalResult>& hal) {
  std::array<std::string, 5> c = {kDash, kDash, kDash, kDash, kDash};
  if (!hal) return c;
  if (hal->status) c[0] = Badge(*hal->status);
  if (hal->correction_m) c[1] = Fmt(1000 * *hal->correction_m, 1);
  if (hal->final_error_m) c[2] = Fmt(*hal->final_error_m * 1000, 2);
  if (hal->beams_used) c[3] = FmtAuto(*hal->beams_used) + (hal->beams ? " / " + FmtAuto(*hal->beams) : "");
  if (hal->outliers) c[4] = FmtAuto(*hal->outliers);
  return c;
}

void StationTable(std::ostringstream& h, const std::vector<StationRow>& stations) {
  h << "<div class=\"card\"><h3>Stations</h3><table><thead><tr><th>Station</th><th>Group</th><th>Loc.</th>"
       "<th>Status</th><th>HAL</th><th class=\"n\">HAL correction [mm]</th><th class=\"n\">HAL error after [mm]</th>"
       "<th class=\"n\">beams used</th><th class=\"n\">outliers</th><th class=\"n\">collisions</th><th>Failure</th>"
       "</tr></thead><tbody>";
  for (const StationRow& t : stations) {
    const auto hal = StationHalCells(t.hal);
    h << RowOpen(t.state) << "<td>" << Esc(t.name) << "</td><td>" << Esc(t.group) << "</td><td>" << Esc(t.location)
      << "</td><td>" << Badge(t.state) << "</td><td>" << hal[0] << "</td><td class=\"n\">" << hal[1]
      << "</td><td class=\"n\">" << hal[2] << "</td><td class=\"n\">" << hal[3] << "</td><td class=\"n\">" << hal[4]
      << "</td><td class=\"n\">" << (t.collisions ? FmtAuto(*t.collisions) : kDash) << "</td><td>" << Esc(t.failure)
      << "</td></tr>";
  }
  h << "</tbody></table></div>";
}

// An event's fields as one line: "what" bare, the others after their key.
std::string EventLine(const Event& e) {
  std::string text;
  for (const auto& [key, value] : e.fields) {
    if (!text.empty()) text += " &#183; ";
    if (key != "what") text += "<span class=\"k\">" + Esc(key) + "</span> ";
    text += Esc(value);
  }
  return text;
}

bool IsBadEvent(const std::string& text) {
  return text.find("fail") != std::string::npos || text.find("collision") != std::string::npos ||
         text.find("abort") != std::string::npos;
}

}  // namespace

void Tasks(std::ostringstream& h, const std::vector<TaskRow>& tasks, const std::vector<StationRow>& stations) {
  h << "<h2 id=\"tasks\">Tasks</h2>";
  if (tasks.empty() && stations.empty()) {
    h << "<p>Task status: " << kNa << ".</p>";
    return;
  }
  if (!tasks.empty()) TaskTable(h, tasks);
  if (!stations.empty()) StationTable(h, stations);
}

void Deviations(std::ostringstream& h, const std::vector<SurfaceOffsets>& offsets) {
  if (offsets.empty()) return;
  h << "<div class=\"card\"><h3>As-built deviations found by HAL</h3><p>HAL fuses the estimator's position with "
       "the beams, each referenced surface allowed an offset along its normal within its as-built tolerance "
       "(docs/hal.md). The offsets it settled on, per location:</p><table><thead><tr><th>Loc.</th><th>Surface</th>"
       "<th class=\"n\">HAL runs</th><th class=\"n\">mean offset [mm]</th><th class=\"n\">min [mm]</th>"
       "<th class=\"n\">max [mm]</th><th class=\"n\">tolerance (1&#963;) [mm]</th></tr></thead><tbody>";
  for (const SurfaceOffsets& a : offsets) {
    const double mean = common::Mean(a.offset_mm);
    const bool big = std::abs(mean) > a.tolerance_mm;
    h << "<tr><td>" << Esc(a.location) << "</td><td>" << Esc(a.component) << "</td><td class=\"n\">"
      << a.offset_mm.size() << "</td><td class=\"n" << (big ? " badt" : "") << "\">" << Fmt(mean, 1)
      << "</td><td class=\"n\">" << Fmt(*std::min_element(a.offset_mm.begin(), a.offset_mm.end()), 1)
      << "</td><td class=\"n\">" << Fmt(*std::max_element(a.offset_mm.begin(), a.offset_mm.end()), 1)
      << "</td><td class=\"n\">" << Fmt(a.tolerance_mm, 1) << "</td></tr>";
  }
  h << "</tbody></table></div>";
}

void Events(std::ostringstream& h, const std::vector<Event>& events, std::size_t events_total) {
  h << "<h2 id=\"events\">Events</h2>";
  if (events_total == 0) {
    h << "<p>Events: " << kNa << ".</p>";
    return;
  }
  h << "<div class=\"card events\"><table><thead><tr><th class=\"n\">t [s]</th><th>Event</th></tr></thead><tbody>";
  for (const Event& e : events) {
    const std::string text = EventLine(e);
    h << "<tr" << (IsBadEvent(text) ? " class=\"fail\"" : "") << "><td class=\"n\">" << (e.t_s ? Fmt(*e.t_s, 2) : "")
      << "</td><td>" << text << "</td></tr>";
  }
  h << "</tbody></table>";
  if (events_total > events.size())
    h << "<p class=\"legend\">" << events_total - events.size() << " later events not shown.</p>";
  h << "</div>";
}

// ---------------------------------------------------------------------------
// Renders.

namespace {

// *.png files in `dir` not in `listed`, sorted by name.
std::vector<std::string> UnlistedPictures(const std::string& dir, const std::set<std::string>& listed) {
  std::vector<std::string> extra;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file(ec) && e.path().extension() == ".png" && !listed.count(name)) extra.push_back(name);
  }
  std::sort(extra.begin(), extra.end());
  return extra;
}

void Picture(std::ostringstream& h, const Image& im, const std::string& dir) {
  h << "<figure>";
  const PictureFile p = ReadPicture(dir, im.file);
  if (p.refused.empty())
    h << "<img alt=\"" << Esc(im.caption) << "\" loading=\"lazy\" src=\"" << PngDataUri(p.png) << "\">";
  else
    h << "<p>" << LeftOut(im.file, p.refused) << "</p>";
  h << "<figcaption>" << Esc(im.caption)
    << (im.caption != im.file ? " <span class=\"k\">" + Esc(im.file) + "</span>" : "") << "</figcaption></figure>";
}

}  // namespace

void Renders(std::ostringstream& h, const RunResults& r, const std::string& dir) {
  h << "<h2 id=\"renders\">Renders</h2>";
  std::vector<Image> images = r.images;
  std::set<std::string> listed;
  for (const auto& im : images) listed.insert(im.file);
  if (r.site.plan_image) listed.insert(*r.site.plan_image);  // shown in the plan view
  for (const auto& f : UnlistedPictures(dir, listed)) images.push_back({f, f});
  if (images.empty()) {
    h << "<p>Renders: " << kNa << ".</p>";
    return;
  }
  h << "<div class=\"imgs\">";
  for (const auto& im : images) Picture(h, im, dir);
  h << "</div>";
}

}  // namespace waco::runner::report

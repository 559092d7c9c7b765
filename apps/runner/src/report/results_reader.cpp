#include "results_reader.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "waco/common/stats.hpp"
#include "waco/runner/input_file.hpp"

namespace waco::runner::report {

using nlohmann::json;

namespace {

// ---------------------------------------------------------------------------
// Typed accessors. `path` is the JSON path of the object read, for errors.

std::string Join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }
std::string Index(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

// The field, or nullptr when it is absent or null (or `obj` is no object).
const json* Get(const json& obj, const std::string& key) {
  if (!obj.is_object()) return nullptr;
  const auto it = obj.find(key);
  return it == obj.end() || it->is_null() ? nullptr : &*it;
}

[[noreturn]] void Wrong(const std::string& field, const char* expected, const json& got) {
  throw FieldError(field, std::string("expected ") + expected + ", got " + got.type_name() + " " + ShortDump(got, 40));
}

std::optional<double> Num(const json& obj, const std::string& key, const std::string& path) {
  const json* v = Get(obj, key);
  if (!v) return std::nullopt;
  if (!v->is_number()) Wrong(Join(path, key), "a number or null", *v);
  return v->get<double>();
}

// A string; a number or boolean as its JSON text.
std::optional<std::string> Str(const json& obj, const std::string& key, const std::string& path) {
  const json* v = Get(obj, key);
  if (!v) return std::nullopt;
  if (v->is_string()) return v->get<std::string>();
  if (v->is_number() || v->is_boolean()) return v->dump();
  Wrong(Join(path, key), "a string", *v);
}

std::optional<bool> Bool(const json& obj, const std::string& key, const std::string& path) {
  const json* v = Get(obj, key);
  if (!v) return std::nullopt;
  if (!v->is_boolean()) Wrong(Join(path, key), "a boolean", *v);
  return v->get<bool>();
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

// A point [x, y, ...] of at least two numbers; null is no point.
std::optional<XyPoint> Xy(const json& v, const std::string& path) {
  if (v.is_null()) return std::nullopt;
  if (!v.is_array() || v.size() < 2 || !v[0].is_number() || !v[1].is_number())
    Wrong(path, "an array of at least two numbers", v);
  return std::make_pair(v[0].get<double>(), v[1].get<double>());
}

// ---------------------------------------------------------------------------
// Header and dots.

RunInfo ReadInfo(const json& r) {
  RunInfo info;
  info.scenario = Str(r, "scenario", "");
  info.status = Str(r, "status", "");
  info.scenario_file = Str(r, "scenario_file", "");
  info.robot = Str(r, "robot", "");
  if (const json* b = Obj(r, "build", "")) info.build_git = Str(*b, "git", "build");
  const json* seed = Get(r, "seed");
  if (seed && !seed->is_number()) Wrong("seed", "a number", *seed);
  if (seed) info.seed = seed->dump();
  info.sim_time_s = Num(r, "sim_time_s", "");
  info.wall_time_s = Num(r, "wall_time_s", "");
  info.real_time_factor = Num(r, "real_time_factor", "");
  return info;
}

Dot ReadDot(const json& t, const std::string& p, std::size_t i) {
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
  if (const json* e = Get(t, "executed_xyz_m")) Xy(*e, Join(p, "executed_xyz_m"));  // checked, not shown
  d.ok = Bool(t, "ok", p).value_or(d.abs_mm.has_value());
  return d;
}

std::vector<Dot> ReadDots(const json& r) {
  std::vector<Dot> dots;
  if (const json* tasks = Arr(r, "tasks", ""))
    for (std::size_t i = 0; i < tasks->size(); ++i) dots.push_back(ReadDot((*tasks)[i], Index("tasks", i), i));
  return dots;
}

// ---------------------------------------------------------------------------
// Groups: per location, the dots' errors and the run's Table I figures.

Group& GroupNamed(std::vector<Group>& groups, const std::string& name) {
  for (auto& g : groups)
    if (g.name == name) return g;
  groups.push_back(Group{name, {}, std::nullopt});
  return groups.back();
}

LocationStats& LocationNamed(Group& g, const std::string& location) {
  for (auto& l : g.locations)
    if (l.location == location) return l;
  g.locations.push_back(LocationStats{});
  g.locations.back().location = location;
  return g.locations.back();
}

LocationStats& At(std::vector<Group>& groups, const std::string& group, const std::string& location) {
  return LocationNamed(GroupNamed(groups, group), location);
}

// Distances between every pair of points (the paper's relative error).
std::vector<double> PairDistances(const std::vector<XyPoint>& e) {
  std::vector<double> d;
  for (std::size_t i = 0; i < e.size(); ++i)
    for (std::size_t j = i + 1; j < e.size(); ++j) d.push_back(std::hypot(e[i].first - e[j].first, e[i].second - e[j].second));
  return d;
}

// Every dot's location appears, placed or not; the errors of the placed ones.
void AddDotErrors(std::vector<Group>& groups, const std::vector<Dot>& dots) {
  for (const Dot& d : dots) {
    LocationStats& l = At(groups, d.group, d.location);
    if (!d.placed()) continue;
    l.abs_mm.push_back(*d.abs_mm);
    if (d.lat_mm && d.vert_mm) l.lat_vert.push_back({*d.lat_mm, *d.vert_mm});
  }
  for (auto& g : groups)
    for (auto& l : g.locations) l.rel_mm = PairDistances(l.lat_vert);
}

// The Table I figures as the run summarised them; false when there is no summary.
bool AddSummary(const json& r, std::vector<Group>& groups) {
  bool have_summary = false;
  if (const json* summary = Arr(r, "summary", "")) {
    for (std::size_t i = 0; i < summary->size(); ++i) {
      const std::string p = Index("summary", i);
      const json& row = (*summary)[i];
      RequireObject(row, p);
      LocationStats& l = At(groups, Str(row, "group", p).value_or(""), Str(row, "location", p).value_or(""));
      l.ref_m = Num(row, "lateral_reference_distance_m", p);
      l.mean_abs_mm = Num(row, "mean_abs_error_mm", p);
      l.mean_rel_mm = Num(row, "mean_rel_error_mm", p);
      l.dots = static_cast<int>(Num(row, "dots", p).value_or(0));
      have_summary = true;
    }
  }
  return have_summary;
}

// An older results file without a summary: the same means from the dots.
void MeansFromDots(std::vector<Group>& groups) {
  for (auto& g : groups)
    for (auto& l : g.locations) {
      l.dots = static_cast<int>(l.abs_mm.size());
      if (!l.abs_mm.empty()) l.mean_abs_mm = common::Mean(l.abs_mm);
      if (!l.rel_mm.empty()) l.mean_rel_mm = common::Mean(l.rel_mm);
    }
}

// The dots' reference distances where the summary gives none (ReadDots checked the tasks).
void AddReferenceDistances(const json& r, std::vector<Group>& groups) {
  const json* tasks = Get(r, "tasks");
  if (!tasks) return;
  for (std::size_t i = 0; i < tasks->size(); ++i) {
    const json& t = (*tasks)[i];
    if (auto ref = Num(t, "lateral_reference_distance_m", Index("tasks", i))) {
      LocationStats& l = At(groups, Str(t, "group", "").value_or(""), Str(t, "location", "").value_or(""));
      if (!l.ref_m) l.ref_m = ref;
    }
  }
}

void AddGrowth(const json& r, std::vector<Group>& groups) {
  const json* by = Obj(r, "summary_by_group", "");
  if (!by) return;
  for (auto it = by->begin(); it != by->end(); ++it) {
    const std::string p = Join("summary_by_group", it.key());
    RequireObject(it.value(), p);
    if (auto grows = Bool(it.value(), "grows_with_distance", p)) GroupNamed(groups, it.key()).grows = grows;
  }
}

std::vector<Group> ReadGroups(const json& r, const std::vector<Dot>& dots) {
  std::vector<Group> groups;
  AddDotErrors(groups, dots);
  if (!AddSummary(r, groups)) MeansFromDots(groups);
  AddReferenceDistances(r, groups);
  AddGrowth(r, groups);
  for (auto& g : groups)
    std::sort(g.locations.begin(), g.locations.end(),
              [](const LocationStats& a, const LocationStats& b) { return a.location < b.location; });
  return groups;
}

// ---------------------------------------------------------------------------
// Site and paths.

std::array<double, 4> ReadWall(const json& e, const std::string& p) {
  if (e.is_array() && e.size() == 4 && std::all_of(e.begin(), e.end(), [](const json& v) { return v.is_number(); }))
    return {e[0].get<double>(), e[1].get<double>(), e[2].get<double>(), e[3].get<double>()};
  if (e.is_array() && e.size() == 2) {
    const auto a = Xy(e[0], p + "[0]"), b = Xy(e[1], p + "[1]");
    return {a->first, a->second, b->first, b->second};
  }
  Wrong(p, "[x0, y0, x1, y1]", e);
}

Site ReadSite(const json& r) {
  Site site;
  const json* s = Obj(r, "site", "");
  if (!s) return site;
  if (const json* w = Arr(*s, "walls", "site"))
    for (std::size_t i = 0; i < w->size(); ++i) site.walls.push_back(ReadWall((*w)[i], Index("site.walls", i)));
  site.plan_image = Str(*s, "plan_image", "site");
  return site;
}

std::vector<Path> ReadPaths(const json& r) {
  std::vector<Path> paths;
  const json* ps = Arr(r, "paths", "");
  if (!ps) return paths;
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
  return paths;
}

json Figures(const json& r, const std::string& field) {
  const json* j = Obj(r, field, "");
  return j ? *j : json();
}

// ---------------------------------------------------------------------------
// Tasks and stations.

// Norm of a vector of numbers (entries of another type count as 0).
double NormOf(const json& c, const std::string& path) {
  if (!c.is_array()) Wrong(path, "an array", c);
  double n2 = 0;
  for (const auto& v : c)
    if (v.is_number()) n2 += v.get<double>() * v.get<double>();
  return std::sqrt(n2);
}

TaskRow ReadTaskRow(const json& t, const std::string& p) {
  RequireObject(t, p);
  TaskRow row;
  row.state = Str(t, "status", p).value_or(Str(t, "state", p).value_or("unknown"));
  if (const json* hj = Obj(t, "hal", p)) {
    row.hal = HalResult{};
    row.hal->status = Str(*hj, "status", Join(p, "hal"));
    row.hal->final_error_m = Num(*hj, "final_error_m", Join(p, "hal"));
  }
  row.reach_error_m = Num(t, "estimated_reach_error_m", p);
  row.id = Str(t, "id", p).value_or("");
  row.type = Str(t, "type", p).value_or("");
  row.location = Str(t, "location", p).value_or("");
  row.group = Str(t, "group", p).value_or("");
  row.t_start_s = Num(t, "t_start_s", p);
  row.t_end_s = Num(t, "t_end_s", p);
  row.reason = Str(t, "reason", p).value_or("");
  return row;
}

HalResult ReadStationHal(const json& hj, const std::string& hp) {
  HalResult hal;
  hal.status = Str(hj, "status", hp);
  if (const json* c = Get(hj, "correction_m")) hal.correction_m = NormOf(*c, Join(hp, "correction_m"));
  hal.final_error_m = Num(hj, "final_error_m", hp);
  hal.beams_used = Num(hj, "beams_used", hp);
  hal.beams = Num(hj, "beams", hp);
  hal.outliers = Num(hj, "outliers", hp);
  return hal;
}

StationRow ReadStationRow(const json& t, const std::string& p) {
  RequireObject(t, p);
  StationRow row;
  row.state = Str(t, "status", p).value_or("unknown");
  if (const json* hj = Obj(t, "hal", p)) row.hal = ReadStationHal(*hj, Join(p, "hal"));
  row.collisions = Num(t, "collisions", p);
  row.name = Str(t, "name", p).value_or("");
  row.group = Str(t, "group", p).value_or("");
  row.location = Str(t, "location", p).value_or("");
  row.failure = Str(t, "failure", p).value_or("");
  return row;
}

// The rows are read only when there is a task or station to show.
void ReadTasks(const json& r, RunResults& out) {
  const json* ts = Arr(r, "task_status", "");
  const json* st = Arr(r, "stations", "");
  if ((!ts || ts->empty()) && (!st || st->empty())) return;
  if (ts)
    for (std::size_t i = 0; i < ts->size(); ++i) out.tasks.push_back(ReadTaskRow((*ts)[i], Index("task_status", i)));
  if (st)
    for (std::size_t i = 0; i < st->size(); ++i)
      out.stations.push_back(ReadStationRow((*st)[i], Index("stations", i)));
}

// The surfaces of the HAL runs that fused the estimator's prior, by (location, component).
std::vector<SurfaceOffsets> ReadSurfaceOffsets(const json& r) {
  std::map<std::pair<std::string, std::string>, SurfaceOffsets> by;
  if (const json* ts = Arr(r, "task_status", ""))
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
        const std::string component = Str((*sf)[k], "component", sp).value_or("?");
        SurfaceOffsets& s = by[{loc, component}];
        s.location = loc;
        s.component = component;
        s.offset_mm.push_back(*off);
        s.tolerance_mm = Num((*sf)[k], "tolerance_mm", sp).value_or(0.0);
      }
    }
  std::vector<SurfaceOffsets> out;
  for (auto& [key, s] : by) out.push_back(std::move(s));
  return out;
}

// ---------------------------------------------------------------------------
// Events and pictures.

std::string EventText(const json& v) {
  return v.is_string() ? v.get<std::string>() : v.dump().substr(0, kEventValueChars);
}

Event ReadEvent(const json& e, const std::string& p) {
  Event ev;
  if (!e.is_object()) {
    ev.fields.push_back({"what", EventText(e)});
    return ev;
  }
  ev.t_s = Num(e, "t_s", p);
  for (auto it = e.begin(); it != e.end(); ++it)
    if (it.key() != "t_s") ev.fields.push_back({it.key(), EventText(it.value())});
  return ev;
}

void ReadEvents(const json& r, RunResults& out) {
  const json* ev = Arr(r, "events", "");
  if (!ev) return;
  out.events_total = ev->size();
  for (std::size_t i = 0; i < std::min(ev->size(), kEventsShown); ++i)
    out.events.push_back(ReadEvent((*ev)[i], Index("events", i)));
}

std::vector<Image> ReadImages(const json& r) {
  std::vector<Image> images;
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
        continue;
      }
      RequireObject(e, p);
      const std::string f = Str(e, "file", p).value_or("");
      if (f.empty()) throw FieldError(Join(p, "file"), "missing: an image entry names its file");
      add(f, Str(e, "caption", p).value_or(f));
    }
  for (const char* key : {"renders", "station_renders"})  // lenient: entries without a file are skipped
    if (const json* list = Arr(r, key, ""))
      for (const auto& e : *list) {
        if (e.is_string()) add(e.get<std::string>(), e.get<std::string>());
        else if (e.is_object() && e.contains("file") && e["file"].is_string())
          add(e["file"].get<std::string>(), e.value("caption", e["file"].get<std::string>()));
      }
  return images;
}

// ---------------------------------------------------------------------------
// Profile.

// The path of an entry keyed by a name that may hold dots: profile.components["icp.align"].
std::string Keyed(const std::string& path, const std::string& key) { return path + "[\"" + key + "\"]"; }

// `read(key, entry, path)` for each entry of the object profile.<field>, each checked to be an object.
template <class Read>
void ForEachProfileEntry(const json& p, const char* field, Read read) {
  const json* entries = Obj(p, field, "profile");
  if (!entries) return;
  for (auto it = entries->begin(); it != entries->end(); ++it) {
    const std::string path = Keyed(Join("profile", field), it.key());
    RequireObject(it.value(), path);
    read(it.key(), it.value(), path);
  }
}

std::vector<ProfileComponent> ReadProfileComponents(const json& p) {
  std::vector<ProfileComponent> out;
  ForEachProfileEntry(p, "components", [&](const std::string& name, const json& c, const std::string& cp) {
    ProfileComponent pc;
    pc.name = name;
    pc.thread = Str(c, "thread", cp).value_or("other");
    pc.calls = Num(c, "calls", cp);
    pc.wall_ms = Num(c, "wall_ms_per_sim_s", cp);
    pc.self_wall_ms = Num(c, "self_wall_ms_per_sim_s", cp);
    pc.cpu_ms = Num(c, "cpu_ms_per_sim_s", cp);
    pc.mean_wall_us = Num(c, "mean_wall_us", cp);
    Num(c, "cpu_samples", cp);  // checked, not shown
    out.push_back(pc);
  });
  std::stable_sort(out.begin(), out.end(), [](const ProfileComponent& a, const ProfileComponent& b) {
    return a.wall_ms.value_or(0.0) > b.wall_ms.value_or(0.0);
  });
  return out;
}

std::vector<ProfileThread> ReadProfileThreads(const json& p) {
  std::vector<ProfileThread> out;
  ForEachProfileEntry(p, "threads", [&](const std::string& name, const json& t, const std::string& tp) {
    out.push_back({name, Num(t, "cpu_ms_per_sim_s", tp), Num(t, "in_sections_ms_per_sim_s", tp)});
  });
  return out;
}

std::optional<CriticalPath> ReadCriticalPath(const json& p) {
  const std::string cp = "profile.critical_path";
  const json* c = Obj(p, "critical_path", "profile");
  if (!c) return std::nullopt;
  CriticalPath path;
  path.thread = Str(*c, "thread", cp).value_or("?");
  path.wall_ms = Num(*c, "wall_ms_per_sim_s", cp);
  path.in_sections_ms = Num(*c, "in_sections_ms_per_sim_s", cp);
  path.waiting_ms = Num(*c, "waiting_ms_per_sim_s", cp);
  path.outside_sections_ms = Num(*c, "outside_sections_ms_per_sim_s", cp);
  if (const json* parts = Arr(*c, "parts", cp))
    for (std::size_t i = 0; i < parts->size(); ++i) {
      const std::string pp = Index(Join(cp, "parts"), i);
      RequireObject((*parts)[i], pp);
      path.parts.push_back({Str((*parts)[i], "component", pp).value_or("?"),
                            Num((*parts)[i], "self_wall_ms_per_sim_s", pp)});
    }
  return path;
}

std::optional<RunProfile> ReadProfile(const json& r) {
  const json* p = Obj(r, "profile", "");
  if (!p) return std::nullopt;
  RunProfile out;
  out.enabled = Bool(*p, "enabled", "profile");
  out.cpu_sample_every = Num(*p, "cpu_sample_every", "profile");
  out.sim_time_s = Num(*p, "sim_time_s", "profile");
  out.wall_time_s = Num(*p, "wall_time_s", "profile");
  out.components = ReadProfileComponents(*p);
  out.threads = ReadProfileThreads(*p);
  out.critical_path = ReadCriticalPath(*p);
  if (const json* o = Obj(*p, "overhead", "profile")) {
    out.overhead_share = Num(*o, "share_of_wall_time", "profile.overhead");
    out.overhead_ms = Num(*o, "estimated_ms", "profile.overhead");
    out.overhead_scopes = Num(*o, "scopes", "profile.overhead");
  }
  return out;
}

}  // namespace

// The fields are read (and checked) in the order the page shows them.
RunResults ReadResults(const json& r) {
  RunResults out;
  out.dots = ReadDots(r);
  out.groups = ReadGroups(r, out.dots);
  out.info = ReadInfo(r);
  out.site = ReadSite(r);
  out.paths = ReadPaths(r);
  out.navigation = Figures(r, "navigation");
  out.mpc = Figures(r, "mpc");
  out.estimator = Figures(r, "estimator");
  out.realtime = Figures(r, "realtime");
  out.device_stop = Figures(r, "device_stop");
  out.profile = ReadProfile(r);
  // The per-component tables are long; the card shows the manager's and the links'.
  if (out.realtime.is_object()) out.realtime.erase("components");
  ReadTasks(r, out);
  out.surface_offsets = ReadSurfaceOffsets(r);
  ReadEvents(r, out);
  out.images = ReadImages(r);
  return out;
}

}  // namespace waco::runner::report

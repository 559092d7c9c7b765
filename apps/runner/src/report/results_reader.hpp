#pragma once
// Reading a run's results.json into the plain structs the report draws
// (waco/runner/report.hpp lists the fields). Absent or null is "not in this
// run" (std::nullopt, an empty list); a value of the wrong type throws
// FieldError naming its path, e.g. "tasks[2].abs_error_mm".

#include <nlohmann/json.hpp>

#include <array>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace waco::runner::report {

struct FieldError : std::runtime_error {
  FieldError(const std::string& field, const std::string& what) : std::runtime_error(what), field(field) {}
  std::string field;  // JSON path, e.g. "summary[1].dots"
};

using XyPoint = std::pair<double, double>;  // building frame [m] unless named otherwise

// The header: what ran, with which seed, how long.
struct RunInfo {
  std::optional<std::string> scenario, status, scenario_file, build_git, robot;   // robot: sim, hil, hardware
  std::optional<std::string> seed;  // as results.json writes it
  std::optional<double> sim_time_s, wall_time_s, real_time_factor;
};

// One commanded dot ("tasks").
struct Dot {
  std::string id, group, location, failure;
  std::optional<double> abs_mm, lat_mm, vert_mm, normal_mm;
  std::optional<XyPoint> commanded_xy;
  bool ok = false;
  bool placed() const { return ok && abs_mm.has_value(); }
};

// One location of a group: Table I figures and the distributions behind them.
struct LocationStats {
  std::string location;
  std::optional<double> ref_m, mean_abs_mm, mean_rel_mm;
  int dots = 0;
  std::vector<double> abs_mm, rel_mm;  // per placed dot and per pair of placed dots
  std::vector<XyPoint> lat_vert;       // lateral, vertical error [mm] per placed dot
};

// Dots of one group (e.g. with and without HAL), in the order the run placed them.
struct Group {
  std::string name;
  std::vector<LocationStats> locations;  // sorted by name
  std::optional<bool> grows;             // summary_by_group.<name>.grows_with_distance
};

struct Site {
  std::vector<std::array<double, 4>> walls;  // x0, y0, x1, y1 [m]
  std::optional<std::string> plan_image;     // file in the run directory
};

struct Path {
  std::string label;
  std::vector<XyPoint> xy;  // robot base [m]
};

// What HAL reported for a task or station.
struct HalResult {
  std::optional<std::string> status;
  std::optional<double> final_error_m, correction_m;  // correction: norm of correction_m
  std::optional<double> beams_used, beams, outliers;
};

struct TaskRow {
  std::string id, type, state, location, group, reason;
  std::optional<double> t_start_s, t_end_s, reach_error_m;
  std::optional<HalResult> hal;  // status and final error only
};

struct StationRow {
  std::string name, group, location, state, failure;
  std::optional<double> collisions;
  std::optional<HalResult> hal;
};

// The offsets HAL settled on for one surface at one location, in the runs that
// fused the estimator's prior.
struct SurfaceOffsets {
  std::string location, component;
  std::vector<double> offset_mm;
  double tolerance_mm = 0.0;  // as the last of those runs gave it
};

// One entry of "events": an object's fields in key order (t_s apart), or a bare
// value as the single field "what". Values are text: strings as they are, other
// JSON cut to kEventValueChars.
struct Event {
  std::optional<double> t_s;
  std::vector<std::pair<std::string, std::string>> fields;
};
constexpr std::size_t kEventsShown = 400;  // the report reads (and checks) the first this many
constexpr std::size_t kEventValueChars = 160;

struct Image {
  std::string file, caption;
};

// The run's always-on profile ("profile", docs/performance.md); every time is
// in ms per simulated second. A figure the file leaves out is std::nullopt.
struct ProfileComponent {
  std::string name, thread;  // name as results.json keys it ("tick.manager", "icp.align@worker")
  std::optional<double> calls, wall_ms, self_wall_ms, cpu_ms, mean_wall_us;  // wall_ms inclusive of nested ones
};
struct ProfileThread {
  std::string name;
  std::optional<double> cpu_ms, in_sections_ms;
};
struct CriticalPathPart {
  std::string component;
  std::optional<double> self_wall_ms;
};
// What the thread that owns simulated time spent its wall time on.
struct CriticalPath {
  std::string thread;
  std::optional<double> wall_ms, in_sections_ms, waiting_ms, outside_sections_ms;
  std::vector<CriticalPathPart> parts;  // as written (largest first)
};
struct RunProfile {
  std::optional<bool> enabled;
  std::optional<double> cpu_sample_every, sim_time_s, wall_time_s;
  std::vector<ProfileComponent> components;  // by inclusive wall time, largest first
  std::vector<ProfileThread> threads;        // in key order
  std::optional<CriticalPath> critical_path;
  std::optional<double> overhead_share, overhead_ms, overhead_scopes;  // share: of the run's wall time (0..1)
};

struct RunResults {
  RunInfo info;
  std::vector<Dot> dots;
  std::vector<Group> groups;  // in the order of first appearance
  Site site;
  std::vector<Path> paths;
  nlohmann::json navigation, mpc, estimator;  // nested figures as written; null when absent
  // A run over the wire (hil, hardware): the executor's and the links' figures,
  // and a device stop; null when absent (lockstep runs).
  nlohmann::json realtime, device_stop;
  std::vector<TaskRow> tasks;
  std::vector<StationRow> stations;
  std::vector<SurfaceOffsets> surface_offsets;  // sorted by location, component
  std::vector<Event> events;                   // at most kEventsShown
  std::size_t events_total = 0;
  std::vector<Image> images;  // "images", "renders", "station_renders", each file once
  std::optional<RunProfile> profile;  // absent or null in older results
};

// Throws FieldError for a field of the wrong type (and whatever nlohmann::json
// throws for a caption of the wrong type in "renders").
RunResults ReadResults(const nlohmann::json& results);

}  // namespace waco::runner::report

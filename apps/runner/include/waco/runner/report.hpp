#pragma once
// The run report: one self-contained HTML page (inline CSS, inline SVG plots,
// renders embedded as base64 data URIs; no external assets) built from a run
// directory's results.json and pictures. `waco report DIR` and the end of
// `waco run` write DIR/report.html.
//
// What it reads from results.json (every part optional; an absent one is shown
// as "not in this run"):
//   scenario, status, seed, sim_time_s, wall_time_s, real_time_factor, build,
//   tasks (the dots), summary / summary_by_group (Table I figures),
//   task_status, stations, navigation, mpc, estimator, events,
//   profile (the always-on profile: a bar chart per component, the threads,
//           the critical path; docs/performance.md),
//   paths:  [{"label": str, "xy_m": [[x, y], ...]}]   robot base paths, building frame
//   site:   {"walls": [[x0, y0, x1, y1], ...], "plan_image": "plan.png"}
//   images: [{"file": "task_A.png", "caption": "..."}]  (also "renders",
//           "station_renders" and any other *.png in DIR)
//           Only PNG files inside DIR are embedded (relative name without "..",
//           resolving inside DIR, regular file, PNG signature, at most 16 MiB);
//           any other entry is left out with a note saying why, never read.
// A field of the wrong type (e.g. "tasks": 3) is an error naming file and field;
// results.json is read within the limits of waco/runner/input_file.hpp.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace waco::runner {

// Reads DIR/results.json and writes DIR/report.html via a temporary file and a
// rename, so an existing report survives any failure. Throws std::runtime_error
// naming the file (and the field) when results.json is missing or malformed.
void WriteReport(const std::string& dir);

// The report page for `results`; pictures are read from `dir`. `source` names
// the results file in error messages.
std::string RenderReportHtml(const nlohmann::json& results, const std::string& dir,
                             const std::string& source = "results.json");

// The report page's style sheet (its classes are the ones report/svg.hpp's
// plots use); `waco tune`'s report page shares it.
const char* ReportCss();

// The paper's Table I (mean positioning errors of a 3x3 dot pattern) with the
// lateral HAL reference distances of its Section IV-C discussion.
struct PaperLocation {
  const char* location;
  double lateral_reference_distance_m;
  double mean_abs_error_mm;
  double mean_rel_error_mm;
};
const std::vector<PaperLocation>& PaperTableI();

}  // namespace waco::runner

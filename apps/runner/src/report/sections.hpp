#pragma once
// The sections of the run report page, in page order; each appends its HTML to
// `h`. Pictures are read from the run directory `dir`.

#include <sstream>
#include <string>
#include <vector>

#include "results_reader.hpp"

namespace waco::runner::report {

// Scenario, status badge, build, seed, times, dots placed, the page's navigation.
void Header(std::ostringstream& h, const RunInfo& info, const std::vector<Dot>& dots);
// The paper's Table I, the error-vs-distance plot, the twin's table per group.
void Accuracy(std::ostringstream& h, const std::vector<Group>& groups);
// Box plots of absolute and relative errors, lateral-vs-vertical scatter per location.
void ErrorPlots(std::ostringstream& h, const std::vector<Group>& groups);
// Every dot's errors (collapsed beyond 30 dots).
void DotTable(std::ostringstream& h, const std::vector<Dot>& dots);
// Walls, paths and commanded dots; the site's plan image when there is one.
void Plan(std::ostringstream& h, const RunResults& r, const std::string& dir);
// Navigation, MPC and estimator figures as key-value tables.
void Figures(std::ostringstream& h, const RunResults& r);
// The run's profile (nothing when results.json has none): wall and CPU time per
// simulated second of each component as bars, the threads, the critical path,
// the real-time factor and the profile's own cost.
void Profile(std::ostringstream& h, const RunResults& r);
// Task and station tables.
void Tasks(std::ostringstream& h, const std::vector<TaskRow>& tasks, const std::vector<StationRow>& stations);
// The surface offsets HAL settled on (nothing when there are none).
void Deviations(std::ostringstream& h, const std::vector<SurfaceOffsets>& offsets);
void Events(std::ostringstream& h, const std::vector<Event>& events, std::size_t events_total);
// The listed pictures, then any other *.png in `dir`, embedded as data URIs.
void Renders(std::ostringstream& h, const RunResults& r, const std::string& dir);

}  // namespace waco::runner::report

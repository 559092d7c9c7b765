#pragma once
// A small SVG plot kit for the run report: pure functions from numbers to
// inline <svg> elements (styled by the page's CSS classes: grid, frame, zero,
// tick, axl, ptitle, note, paper, paperline, wall, dotok, dotbad, loc). Sizes in
// CSS pixels; value axes switch to log10 when the data span more than ~50x.

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace waco::runner::report {

using XyPoint = std::pair<double, double>;

// The i-th colour of the series palette (repeats after eight).
std::string SeriesColour(std::size_t i);

struct BoxSeries {
  std::string label;
  std::vector<double> values;
  std::optional<double> paper_mean;  // drawn as a dashed line
  std::string colour;
};

// One box per series: quartiles, whiskers over the total spread, the points,
// the mean (diamond) and the paper's mean (dashed).
std::string BoxPlot(const std::string& title, const std::string& y_label, const std::vector<BoxSeries>& series);

// Points (lateral, vertical) on equal scales centred on 0, with their mean (+).
std::string ScatterPanel(const std::string& title, const std::vector<XyPoint>& points, const std::string& colour);

struct LineSeries {
  std::vector<XyPoint> xy;  // sorted by x
  std::string colour;
};
struct XMarker {
  double x;
  std::string label;
};
// Lines over x from 0: a reference (dashed black, squares) below coloured series
// (solid, dots); labelled dashed verticals at the markers.
struct LinePlotSpec {
  std::string aria_title, title, x_label, y_label;
  std::vector<XyPoint> reference;  // sorted by x, not empty
  std::vector<LineSeries> series;  // an empty one is skipped
  std::vector<XMarker> markers;
};
std::string LinePlot(const LinePlotSpec& spec);

// Horizontal bars on a linear axis from 0, one row per entry in the given order:
// a light bar of length `backdrop` behind a solid bar of length `value`, a thin
// dark bar of length `overlay` across them; the row's label left of the axis,
// `value_label` right of its longest bar, `tooltip` on hover.
struct BarRow {
  std::string label, value_label, tooltip, colour;
  double value = 0;
  std::optional<double> backdrop, overlay;
};
struct BarChartSpec {
  std::string title, x_label;
  std::vector<BarRow> rows;
  std::string empty_note = "nothing to show";  // written across the plot when there are no rows
};
std::string BarChart(const BarChartSpec& spec);

// Plan view on equal scales in metres: walls, paths (open circle at the start,
// filled at the end) and groups of diamond marks labelled at their centroid.
struct PlanPath {
  std::vector<XyPoint> xy_m;  // an empty path is skipped
  std::string colour;
};
struct PlanMark {
  double x_m, y_m;
  bool ok;  // green, else red
};
struct PlanMarkGroup {
  std::string label;  // shown when the group has marks
  std::vector<PlanMark> marks;
};
std::string PlanPlot(const std::string& title, const std::vector<std::array<double, 4>>& walls_m,
                     const std::vector<PlanPath>& paths, const std::vector<PlanMarkGroup>& mark_groups);

}  // namespace waco::runner::report

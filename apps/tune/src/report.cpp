#include "waco/tune/report.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "report/svg.hpp"
#include "report/text.hpp"
#include "waco/common/config.hpp"
#include "waco/common/io.hpp"
#include "waco/runner/report.hpp"

namespace waco::tune {

using nlohmann::json;
using runner::report::Esc;
using runner::report::FmtAuto;

namespace {

// A figure table cell: the number, or a dash for none.
std::string Cell(const std::optional<double>& v) { return v ? FmtAuto(*v) : "&#8212;"; }

json MetaJson(const Store& store, const std::string& key) {
  const std::optional<std::string> text = store.Meta(key);
  if (!text) throw std::runtime_error(store.path() + ": no '" + key + "' recorded: not a finished waco tune store");
  return json::parse(*text);
}

void Header(std::ostringstream& h, const Store& store, const std::vector<StoredCandidate>& evals) {
  const json result = store.Meta("result") ? json::parse(*store.Meta("result")) : json::object();
  h << "<h1>waco tune &#8212; " << Esc(store.Meta("name").value_or("tuning")) << "</h1>"
    << "<p class=\"legend\">" << Esc(store.Meta("tuning_file").value_or("")) << ", backend "
    << Esc(store.Meta("backend").value_or("?")) << "; every figure below is read from " << Esc(store.path())
    << "</p><table><tbody>";
  const auto row = [&](const std::string& k, const std::string& v) { h << "<tr><th>" << k << "</th><td>" << v << "</td></tr>"; };
  row("evaluations", std::to_string(evals.size()));
  if (result.contains("best_objective"))
    row("best objective", FmtAuto(result["best_objective"].get<double>()) + " (evaluation " +
                              std::to_string(result.value("best_evaluation", 0)) + ")");
  row("initial objective", FmtAuto(evals.front().objective));
  if (result.contains("runs")) row("runs", std::to_string(result["runs"].get<std::size_t>()));
  if (result.contains("runs_failed")) row("runs with a hard failure", std::to_string(result["runs_failed"].get<std::size_t>()));
  if (result.contains("stop_reason")) row("optimizer stopped", Esc(result["stop_reason"].get<std::string>()));
  h << "</tbody></table>";
}

void ObjectivePlot(std::ostringstream& h, const std::vector<StoredCandidate>& evals) {
  runner::report::LinePlotSpec spec;
  spec.aria_title = spec.title = "Objective over evaluations";
  spec.x_label = "evaluation";
  spec.y_label = "objective";
  runner::report::LineSeries each{{}, runner::report::SeriesColour(0)};
  double best = INFINITY;
  for (const StoredCandidate& c : evals) {
    best = std::min(best, c.objective);
    spec.reference.push_back({c.evaluation, best});
    each.xy.push_back({c.evaluation, c.objective});
  }
  spec.series.push_back(each);
  h << "<h2 id=\"objective\">Objective</h2><figure>" << runner::report::LinePlot(spec)
    << "<figcaption>Each evaluation's objective (dots) and the best so far (dashed).</figcaption></figure>";
}

// The baselines the store recorded: [{name, values}] (none in a store without them).
json Baselines(const Store& store) {
  const std::optional<std::string> text = store.Meta("baselines");
  return text ? json::parse(*text) : json::array();
}

std::vector<std::string> BaselineNames(const Store& store) {
  std::vector<std::string> names;
  for (const json& b : Baselines(store)) names.push_back(b["name"].get<std::string>());
  return names;
}

void ParameterTraces(std::ostringstream& h, const Store& store, const json& parameters,
                     const std::vector<StoredCandidate>& evals, const StoredCandidate& best) {
  const json baselines = Baselines(store);
  h << "<h2 id=\"parameters\">Parameters</h2><table><thead><tr><th>path</th><th>min</th><th>max</th><th>scale</th>"
       "<th>initial</th>";
  for (const json& b : baselines) h << "<th>" << Esc(b["name"].get<std::string>()) << "</th>";
  h << "<th>best</th></tr></thead><tbody>";
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    h << "<tr><td>" << Esc(parameters[i]["path"].get<std::string>()) << "</td><td>"
      << FmtAuto(parameters[i]["min"].get<double>()) << "</td><td>" << FmtAuto(parameters[i]["max"].get<double>())
      << "</td><td>" << Esc(parameters[i]["scale"].get<std::string>()) << "</td><td>" << FmtAuto(evals.front().real[i])
      << "</td>";
    for (const json& b : baselines) h << "<td>" << FmtAuto(b["values"].at(i).get<double>()) << "</td>";
    h << "<td>" << FmtAuto(best.real[i]) << "</td></tr>";
  }
  h << "</tbody></table><div style=\"display:flex;flex-wrap:wrap;gap:12px\">";
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    runner::report::LinePlotSpec spec;
    spec.title = spec.aria_title = parameters[i]["path"].get<std::string>();
    spec.x_label = "evaluation";
    spec.y_label = "value";
    runner::report::LineSeries trace{{}, runner::report::SeriesColour(i + 1)};
    for (const StoredCandidate& c : evals) trace.xy.push_back({c.evaluation, c.real[i]});
    spec.reference = {{evals.front().evaluation, best.real[i]}, {evals.back().evaluation, best.real[i]}};
    spec.series.push_back(trace);
    h << "<figure>" << runner::report::LinePlot(spec) << "<figcaption>The value per evaluation; dashed: the best.</figcaption></figure>";
  }
  h << "</div>";
}

// The relative change from `from` to `to`, in percent.
std::string Change(const std::optional<double>& from, const std::optional<double>& to) {
  return from && to && *from != 0 ? FmtAuto(100.0 * (*to - *from) / std::abs(*from)) + " %" : "&#8212;";
}

void Validation(std::ostringstream& h, const Store& store, const json& terms, const std::map<std::string, StoredRun>& runs) {
  h << "<h2 id=\"validation\">Validation</h2>";
  const auto columns = ValidationCandidates(store, BaselineNames(store));
  if (columns.size() < 2 || columns.front().first != "initial" || columns.back().first != "best") {
    h << "<p class=\"na\">No validation seeds in this tuning.</p>";
    return;
  }
  const StoredCandidate& initial = columns.front().second;
  h << "<p>The batch's scenarios on the validation seeds (never used while tuning), " << initial.runs
    << " run(s) each: the mean of each figure over the runs that have it. Columns: the initial values, each "
       "baseline of the tuning file, the best values; then the best's change against the initial values and "
       "against each baseline.</p><table><thead><tr><th>figure</th>";
  for (const auto& [name, c] : columns) h << "<th>" << Esc(name) << "</th>";
  for (std::size_t i = 0; i + 1 < columns.size(); ++i) h << "<th>best vs " << Esc(columns[i].first) << "</th>";
  h << "</tr></thead><tbody>";
  for (const json& term : terms) {
    const std::string name = term["name"].get<std::string>();
    h << "<tr><td>" << Esc(name) << " <span class=\"legend\">" << Esc(term["figure"].get<std::string>()) << "</span></td>";
    std::vector<std::optional<double>> means;
    for (const auto& [column, c] : columns) {
      const auto [mean, missing] = MeanFigure(c, runs, name);
      means.push_back(mean);
      h << "<td>" << Cell(mean) << (missing ? " (" + std::to_string(missing) + " lack it)" : "") << "</td>";
    }
    for (std::size_t i = 0; i + 1 < columns.size(); ++i) h << "<td>" << Change(means[i], means.back()) << "</td>";
    h << "</tr>";
  }
  h << "<tr><td>runs with a hard failure</td>";
  for (const auto& [name, c] : columns) h << "<td>" << c.failed_runs << "</td>";
  h << "<td colspan=\"" << columns.size() - 1 << "\"></td></tr><tr><td><b>objective</b></td>";
  for (const auto& [name, c] : columns) h << "<td>" << FmtAuto(c.objective) << "</td>";
  h << "<td colspan=\"" << columns.size() - 1 << "\"></td></tr></tbody></table>";
}

void Failures(std::ostringstream& h, const Store& store, const std::map<std::string, StoredRun>& runs) {
  h << "<h2 id=\"failures\">Failures</h2>";
  std::ostringstream rows;
  int n = 0;
  std::vector<std::string> phases = {kPhaseTune, kPhaseValidateInitial};
  for (const std::string& b : BaselineNames(store)) phases.push_back(kPhaseValidateBaselinePrefix + b);
  phases.emplace_back(kPhaseValidateBest);
  for (const std::string& phase : phases)
    for (const StoredCandidate& c : store.Candidates(phase))
      for (const std::string& k : c.run_keys) {
        const StoredRun& r = runs.at(k);
        if (r.failures.empty()) continue;
        std::string failures;
        for (const auto& f : r.failures) failures += (failures.empty() ? "" : ", ") + f;
        rows << "<tr><td>" << Esc(phase) << " " << c.evaluation << "</td><td>"
             << Esc(std::filesystem::path(r.spec.scenario).filename().string()) << "</td><td>" << r.spec.seed
             << "</td><td>" << common::EnumName(r.outcome.state) << "</td><td>" << r.outcome.exit_code << "</td><td>"
             << Esc(failures) << "</td><td>" << Esc(r.outcome.error) << "</td><td>" << Esc(r.spec.out_dir) << "</td></tr>";
        ++n;
      }
  if (n == 0) {
    h << "<p>No run had a hard failure.</p>";
    return;
  }
  h << "<p>" << n << " run(s) of the candidates below had hard failures (their penalty is in the objective, "
    << "docs/tuning.md).</p><div class=\"events\"><table><thead><tr><th>candidate</th><th>scenario</th><th>seed</th>"
       "<th>state</th><th>exit</th><th>failures</th><th>error</th><th>folder</th></tr></thead><tbody>"
    << rows.str() << "</tbody></table></div>";
}

}  // namespace

std::string RenderTuningReport(const Store& store) {
  const json parameters = MetaJson(store, "parameters"), terms = MetaJson(store, "terms");
  const std::vector<StoredCandidate> evals = store.Candidates(kPhaseTune);
  if (evals.empty()) throw std::runtime_error(store.path() + ": no evaluation stored");
  const StoredCandidate* best = &evals.front();
  for (const StoredCandidate& c : evals)
    if (c.objective < best->objective) best = &c;
  std::map<std::string, StoredRun> runs;
  for (StoredRun& r : store.Runs()) runs.emplace(r.spec.key, std::move(r));
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>"
    << Esc(store.Meta("name").value_or("tuning")) << " &#8212; waco tune report</title><style>" << runner::ReportCss()
    << "</style></head><body><main>";
  Header(h, store, evals);
  ObjectivePlot(h, evals);
  ParameterTraces(h, store, parameters, evals, *best);
  Validation(h, store, terms, runs);
  Failures(h, store, runs);
  h << "<footer>waco tune report, from the evaluation store only.</footer></main></body></html>\n";
  return h.str();
}

void WriteTuningReport(const Store& store, const std::string& path) {
  common::WriteFileAtomic(path, RenderTuningReport(store));
}

}  // namespace waco::tune

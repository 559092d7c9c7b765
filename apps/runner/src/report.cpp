#include "waco/runner/report.hpp"

#include <sstream>
#include <stdexcept>

#include "report/results_reader.hpp"
#include "report/sections.hpp"
#include "report/text.hpp"
#include "waco/common/io.hpp"
#include "waco/runner/input_file.hpp"

// The page: results.json read into plain structs (report/results_reader), the
// sections drawn from them (report/sections, plots by report/svg), one style sheet.

namespace waco::runner {

using nlohmann::json;

const std::vector<PaperLocation>& PaperTableI() {
  // Table I and the discussion of Section IV-C (reference distances).
  static const std::vector<PaperLocation> rows = {
      {"A", 1.7, 7.0, 3.3}, {"B", 11.5, 32.9, 3.8}, {"C", 4.0, 26.1, 5.9}};
  return rows;
}

namespace {

// The page's style sheet (the classes the SVG plots use are listed in report/svg.hpp).
const char* const kCss = R"(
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

}  // namespace

const char* ReportCss() { return kCss; }

std::string RenderReportHtml(const json& r, const std::string& dir, const std::string& source) {
  if (!r.is_object())
    throw std::runtime_error(source + ": expected a JSON object at the top level, got " + std::string(r.type_name()));
  report::RunResults results;
  try {
    results = report::ReadResults(r);
  } catch (const report::FieldError& e) {
    throw std::runtime_error(source + ": field '" + e.field + "': " + e.what());
  }
  using report::Esc;
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
       "<meta name=\"viewport\" content=\"width=device-width,initial-scale=1\"><title>"
    << Esc(results.info.scenario.value_or("run")) << " &#8212; waco report</title><style>" << kCss
    << ".okt{color:var(--ok)}.badt{color:var(--bad)}</style></head><body><main>";
  report::Header(h, results.info, results.dots);
  report::Accuracy(h, results.groups);
  report::ErrorPlots(h, results.groups);
  report::DotTable(h, results.dots);
  report::Plan(h, results, dir);
  report::Figures(h, results);
  report::Profile(h, results);
  report::Tasks(h, results.tasks, results.stations);
  report::Deviations(h, results.surface_offsets);
  report::Events(h, results.events, results.events_total);
  report::Renders(h, results, dir);
  h << "<footer>Written by <code>waco report</code> from " << Esc(source)
    << ". Paper figures: &#8220;A Fully-Integrated Sensing and Control System for High-Accuracy Mobile Robotic "
       "Building Construction&#8221;, Table I and Sec. IV-C.</footer></main></body></html>\n";
  return h.str();
}

void WriteReport(const std::string& dir) {
  const std::string file = dir + "/results.json";
  const json r = ReadJsonFile(file);  // regular file, size and depth limits
  common::WriteFileAtomic(dir + "/report.html", RenderReportHtml(r, dir, file));
}

}  // namespace waco::runner

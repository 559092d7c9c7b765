#include "profile_results.hpp"

#include <algorithm>
#include <string>
#include <vector>

namespace waco::runner {

using nlohmann::json;

namespace {

// The threads that own simulated time: the lockstep loop, or the real-time executor.
bool IsLoopThread(const std::string& name) { return name == "lockstep" || name == "realtime"; }

// A section's key: its name, with its thread when it ran on more than one.
std::string Key(const common::profile::Snapshot& s, const common::profile::SectionFigures& f) {
  const auto n = std::count_if(s.sections.begin(), s.sections.end(), [&](const auto& o) { return o.name == f.name; });
  return n > 1 ? f.name + "@" + f.thread : f.name;
}

json CriticalPath(const common::profile::Snapshot& s, double per, double wall_time_s) {
  std::string loop;
  for (const auto& t : s.threads)
    if (IsLoopThread(t.name)) loop = t.name;
  if (loop.empty()) return nullptr;
  std::vector<const common::profile::SectionFigures*> parts;
  double in_sections_ms = 0.0, waiting_ms = 0.0;
  for (const auto& f : s.sections) {
    if (f.thread != loop) continue;
    parts.push_back(&f);
    in_sections_ms += f.self_wall_ms;
    if (f.name.rfind("wait.", 0) == 0) waiting_ms += f.self_wall_ms;
  }
  std::sort(parts.begin(), parts.end(), [](auto* a, auto* b) { return a->self_wall_ms > b->self_wall_ms; });
  json list = json::array();
  for (const auto* f : parts) list.push_back({{"component", f->name}, {"self_wall_ms_per_sim_s", f->self_wall_ms * per}});
  const double wall_ms = 1e3 * wall_time_s;
  return {{"thread", loop},
          {"wall_ms_per_sim_s", wall_ms * per},
          {"in_sections_ms_per_sim_s", in_sections_ms * per},
          {"waiting_ms_per_sim_s", waiting_ms * per},
          {"outside_sections_ms_per_sim_s", std::max(0.0, wall_ms - in_sections_ms) * per},
          {"parts", list}};
}

}  // namespace

json ProfileResults(const common::profile::Snapshot& s, double sim_time_s, double wall_time_s) {
  const double per = 1.0 / (sim_time_s > 0.0 ? sim_time_s : 1.0);   // 1 / simulated seconds
  json components = json::object();
  for (const auto& f : s.sections)
    components[Key(s, f)] = {{"thread", f.thread},
                             {"calls", f.calls},
                             {"wall_ms_per_sim_s", f.wall_ms * per},
                             {"self_wall_ms_per_sim_s", f.self_wall_ms * per},
                             {"cpu_ms_per_sim_s", f.cpu_ms * per},
                             {"mean_wall_us", f.calls ? 1e3 * f.wall_ms / static_cast<double>(f.calls) : 0.0},
                             {"cpu_samples", f.cpu_samples}};
  json threads = json::object();
  for (const auto& t : s.threads)
    threads[t.name] = {{"cpu_ms_per_sim_s", t.cpu_ms * per}, {"in_sections_ms_per_sim_s", t.in_sections_ms * per}};
  const double overhead_ms = s.EstimatedOverheadMs();
  const common::profile::Params& p = common::profile::CurrentParams();
  return {{"enabled", p.enabled},
          {"cpu_sample_every", p.cpu_sample_every},
          {"sim_time_s", sim_time_s},
          {"wall_time_s", wall_time_s},
          {"components", components},
          {"threads", threads},
          {"critical_path", CriticalPath(s, per, wall_time_s)},
          {"overhead",
           {{"scopes", s.scopes},
            {"cpu_samples", s.cpu_samples},
            {"scope_ns", s.scope_ns},
            {"wall_clock_read_ns", s.wall_clock_read_ns},
            {"cpu_clock_read_ns", s.cpu_clock_read_ns},
            {"estimated_ms", overhead_ms},
            {"share_of_wall_time", wall_time_s > 0.0 ? 1e-3 * overhead_ms / wall_time_s : 0.0}}}};
}

}  // namespace waco::runner

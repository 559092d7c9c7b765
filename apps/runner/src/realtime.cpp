#include "waco/runner/realtime.hpp"

#include <algorithm>
#include <chrono>
#include <functional>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <thread>

#include "waco/common/profile.hpp"
#include "waco/common/stats.hpp"

namespace waco::runner {

using nlohmann::json;

namespace {
json Longest(const std::vector<std::pair<double, double>>& v) {
  json a = json::array();
  for (const auto& [ms, t] : v) a.push_back({{"cycle_ms", ms}, {"t_s", t}});
  return a;
}
}  // namespace

void RealtimeExecutor::Add(const std::string& name, Component* component, double period_s) {
  if (!(period_s > 0) || !std::isfinite(period_s))
    throw std::invalid_argument("component '" + name + "': period " + std::to_string(period_s) + " s must be positive");
  Entry e;
  e.name = name;
  e.component = component;
  e.period_s = period_s;
  e.section = &common::profile::Named("tick." + name);
  e.next_cycle = 1;   // the first cycle at one period, as in lockstep
  entries_.push_back(std::move(e));
}

void RealtimeExecutor::RunUntil(double t_end_s, const std::function<bool()>& stop) {
  if (entries_.empty()) return;
  common::profile::NameThisThread("realtime");
  for (;;) {
    double next_due = std::numeric_limits<double>::infinity();
    for (const Entry& e : entries_) next_due = std::min(next_due, static_cast<double>(e.next_cycle) * e.period_s);
    if (next_due >= t_end_s - 1e-9 && clock_.Now() >= t_end_s - 1e-9) return;
    const double wait_s = next_due - clock_.Now();
    if (wait_s > 0) {
      ++sleeps_;
      std::this_thread::sleep_for(std::chrono::duration<double>(wait_s));
    }
    for (Entry& e : entries_) {
      const double due = static_cast<double>(e.next_cycle) * e.period_s;
      const double start = clock_.Now();
      if (start < due) continue;
      // Later than a whole period: those cycles are gone; run the newest one.
      const auto behind = static_cast<std::uint64_t>(std::floor((start - due) / e.period_s));
      e.skipped += behind;
      e.missed += behind;
      const double due_now = due + static_cast<double>(behind) * e.period_s;
      {
        common::profile::Scope tick(*e.section);
        e.component->Tick(due_now);
      }
      const double end = clock_.Now();
      ++e.cycles;
      e.cycle_ms.push_back(1e3 * (end - start));
      e.longest.emplace_back(e.cycle_ms.back(), due_now);
      std::sort(e.longest.begin(), e.longest.end(), std::greater<>());
      if (e.longest.size() > kLongest) e.longest.pop_back();
      e.lateness_ms.push_back(1e3 * (start - due_now));
      if (end > due_now + e.period_s) ++e.missed;
      e.next_cycle += behind + 1;
    }
    if (stop && stop()) return;
    if (clock_.Now() >= t_end_s) return;
  }
}

double RealtimeExecutor::MissRatio(const std::string& name) const {
  for (const Entry& e : entries_)
    if (e.name == name) return e.cycles + e.skipped == 0 ? 0.0 : static_cast<double>(e.missed) / (e.cycles + e.skipped);
  return 0.0;
}

json RealtimeExecutor::Stats() const {
  json comps = json::object();
  for (const Entry& e : entries_) {
    const std::uint64_t due = e.cycles + e.skipped;
    comps[e.name] = {
        {"period_ms", 1e3 * e.period_s},
        {"cycles", e.cycles},
        {"skipped", e.skipped},
        {"missed", e.missed},
        {"deadline_miss_ratio", due == 0 ? 0.0 : static_cast<double>(e.missed) / due},
        {"cycle_ms",
         {{"p50", common::Percentile(e.cycle_ms, 0.50)},
          {"p90", common::Percentile(e.cycle_ms, 0.90)},
          {"p99", common::Percentile(e.cycle_ms, 0.99)},
          {"max", common::Max(e.cycle_ms)}}},
        {"lateness_ms",
         {{"p50", common::Percentile(e.lateness_ms, 0.50)},
          {"p99", common::Percentile(e.lateness_ms, 0.99)},
          {"max", common::Max(e.lateness_ms)}}},
        {"longest", Longest(e.longest)}};
  }
  return {{"components", comps}, {"sleeps", sleeps_}};
}

}  // namespace waco::runner

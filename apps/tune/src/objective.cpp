#include "waco/tune/objective.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace waco::tune {

using nlohmann::json;

namespace {
// Exit status of `waco run` when the run ended with a status other than ok
// (apps/waco/main.cpp): its results.json is complete.
constexpr int kExitRunNotOk = 3;

void Collect(const json& node, const std::vector<FigureStep>& steps, std::size_t at, std::vector<double>& out) {
  if (at == steps.size()) {
    if (node.is_number()) out.push_back(node.get<double>());
    else if (node.is_boolean()) out.push_back(node.get<bool>() ? 1.0 : 0.0);
    return;
  }
  const FigureStep& s = steps[at];
  if (!node.is_object() || !node.contains(s.key)) return;
  const json& child = node[s.key];
  if (!s.index) return Collect(child, steps, at + 1, out);
  if (!child.is_array()) return;
  if (*s.index == kEveryItem) {
    for (const json& item : child) Collect(item, steps, at + 1, out);
  } else if (static_cast<std::size_t>(*s.index) < child.size()) {
    Collect(child[static_cast<std::size_t>(*s.index)], steps, at + 1, out);
  }
}

double Reduced(Reduce r, const std::vector<double>& v) {
  switch (r) {
    case Reduce::kMax: return *std::max_element(v.begin(), v.end());
    case Reduce::kMin: return *std::min_element(v.begin(), v.end());
    case Reduce::kSum: return std::accumulate(v.begin(), v.end(), 0.0);
    case Reduce::kMean: break;
  }
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

double PenaltyOf(const Penalty& p, Failure f) {
  switch (f) {
    case Failure::kLost: return p.lost;
    case Failure::kCrash: return p.crash;
    case Failure::kCollision: return p.collision;
    case Failure::kTimeout: return p.timeout;
    case Failure::kTaskFailed: return p.task_failed;
    case Failure::kLimitExceeded: return p.limit_exceeded;
  }
  return p.crash;
}

std::string StatusOf(const json& r) {
  return r.contains("status") && r["status"].is_string() ? r["status"].get<std::string>() : "";
}

bool AnyTaskNotDone(const json& r) {
  if (!r.contains("task_status") || !r["task_status"].is_array()) return false;
  for (const json& t : r["task_status"])
    if (!t.is_object() || t.value("status", std::string()) != "done") return true;
  return false;
}

}  // namespace

std::vector<FigureStep> ParseFigurePath(const std::string& path) {
  const auto fail = [&](const std::string& why) {
    throw std::invalid_argument("figure '" + path + "': " + why + " (write key.key, key[N] or key[*])");
  };
  std::vector<FigureStep> steps;
  std::size_t at = 0;
  while (at <= path.size()) {
    const std::size_t end = std::min(path.find('.', at), path.size());
    const std::string part = path.substr(at, end - at);
    const std::size_t open = part.find('[');
    FigureStep step{part.substr(0, open), std::nullopt};
    if (step.key.empty()) fail("an empty key");
    if (open != std::string::npos) {
      const std::string inner = part.back() == ']' ? part.substr(open + 1, part.size() - open - 2) : "";
      if (inner == "*") step.index = kEveryItem;
      else if (!inner.empty() && inner.find_first_not_of("0123456789") == std::string::npos)
        step.index = std::stol(inner);
      else fail("'" + part + "' is not key[N] or key[*]");
    }
    steps.push_back(step);
    at = end + 1;
  }
  return steps;
}

std::vector<double> FigureValues(const json& results, const std::string& path) {
  std::vector<double> out;
  Collect(results, ParseFigurePath(path), 0, out);
  return out;
}

std::optional<double> Figure(const json& results, const ObjectiveTerm& term) {
  const std::vector<double> v = FigureValues(results, term.figure);
  if (v.empty()) return std::nullopt;
  return Reduced(term.reduce, v);
}

std::vector<Failure> Failures(const RunOutcome& outcome, const json& r) {
  if (outcome.state == RunState::kLost) return {Failure::kLost};
  if (!r.is_object() || (outcome.exit_code != 0 && outcome.exit_code != kExitRunNotOk)) return {Failure::kCrash};
  const std::string status = StatusOf(r);
  if (status == "sim_error" || status == "interrupted" || status == "link_lost" || status.empty())
    return {Failure::kCrash};
  std::vector<Failure> f;
  const bool contacts = r.contains("contacts") && r["contacts"].is_array() && !r["contacts"].empty();
  const std::vector<double> collisions = FigureValues(r, "navigation.collisions");
  if (status == "collision" || contacts || (!collisions.empty() && collisions[0] > 0)) f.push_back(Failure::kCollision);
  if (status == "incomplete") f.push_back(Failure::kTimeout);
  const bool other = status != "ok" && status != "collision" && status != "incomplete";
  if (other || AnyTaskNotDone(r)) f.push_back(Failure::kTaskFailed);
  const std::vector<double> violations = FigureValues(r, "limits.violations");
  if (!violations.empty() && violations[0] > 0) f.push_back(Failure::kLimitExceeded);
  if (f.empty() && outcome.exit_code == kExitRunNotOk) f.push_back(Failure::kTaskFailed);
  return f;
}

RunScore ScoreRun(const Objective& objective, const RunOutcome& outcome, const json& results) {
  RunScore s;
  s.failures = Failures(outcome, results);
  for (const ObjectiveTerm& t : objective.terms) {
    s.figures.push_back(results.is_object() ? Figure(results, t) : std::nullopt);
    s.value += s.figures.back() ? t.weight * *s.figures.back() / t.scale : objective.penalty.missing_figure;
  }
  for (const Failure f : s.failures) s.value += PenaltyOf(objective.penalty, f);
  return s;
}

double AggregateValues(Aggregate aggregate, const std::vector<double>& values) {
  if (values.empty()) throw std::invalid_argument("an objective over no runs");
  if (aggregate == Aggregate::kMax) return *std::max_element(values.begin(), values.end());
  return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

}  // namespace waco::tune

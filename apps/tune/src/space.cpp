#include "waco/tune/space.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace waco::tune {

namespace {
constexpr double kMiddle = 0.5;
// Relative distance within which a mapped value is the parameter's `initial`
// itself (log space round trips are off by an ulp or two).
constexpr double kSnapRelative = 1e-12;

void RequireSameSize(const std::vector<Parameter>& ps, const std::vector<double>& u) {
  if (ps.size() != u.size())
    throw std::invalid_argument("a point of " + std::to_string(u.size()) + " values for " + std::to_string(ps.size()) +
                                " parameters");
}
}  // namespace

double ToReal(const Parameter& p, double u) {
  const double c = std::clamp(u, 0.0, 1.0);
  const double lo = p.min.value(), hi = p.max.value();
  const double v = p.scale == Scale::kLog ? std::exp(std::log(lo) + c * (std::log(hi) - std::log(lo)))
                                          : lo + c * (hi - lo);
  if (p.initial && std::abs(v - *p.initial) <= kSnapRelative * std::abs(*p.initial)) return *p.initial;
  return std::clamp(v, lo, hi);   // exp(log(x)) may land an ulp outside
}

double ToNormalized(const Parameter& p, double value) {
  const double lo = p.min.value(), hi = p.max.value();
  const double v = std::clamp(value, lo, hi);
  if (p.scale == Scale::kLog) return (std::log(v) - std::log(lo)) / (std::log(hi) - std::log(lo));
  return (v - lo) / (hi - lo);
}

std::vector<double> ToReal(const std::vector<Parameter>& ps, const std::vector<double>& u) {
  RequireSameSize(ps, u);
  std::vector<double> out(ps.size());
  for (std::size_t i = 0; i < ps.size(); ++i) out[i] = ToReal(ps[i], u[i]);
  return out;
}

std::vector<double> InitialPoint(const std::vector<Parameter>& ps) {
  std::vector<double> u;
  for (const Parameter& p : ps) u.push_back(p.initial ? ToNormalized(p, *p.initial) : kMiddle);
  return u;
}

std::string ValueText(double value) {
  // nlohmann::json prints doubles as the shortest text that reads back exactly.
  return nlohmann::json(value).dump();
}

std::vector<std::string> OverridesFor(const std::vector<Parameter>& ps, const std::vector<double>& u) {
  return OverridesForValues(ps, ToReal(ps, u));
}

std::vector<std::string> OverridesForValues(const std::vector<Parameter>& ps, const std::vector<double>& values) {
  RequireSameSize(ps, values);
  std::vector<std::string> out;
  for (std::size_t i = 0; i < ps.size(); ++i) out.push_back(ps[i].path + "=" + ValueText(values[i]));
  return out;
}

}  // namespace waco::tune

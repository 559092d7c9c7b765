#include "waco/runner/check.hpp"

#include "waco/runner/input_file.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace waco::runner {

namespace {

// The longest array index a path may name (digits): far above any results.json.
constexpr std::size_t kMaxIndexDigits = 9;

// The index written in path[open + 1, close), or nullopt when it is not 1..9 digits.
std::optional<std::size_t> ParseIndex(const std::string& path, std::size_t open, std::size_t close) {
  const std::string digits = path.substr(open + 1, close - open - 1);
  if (digits.empty() || digits.size() > kMaxIndexDigits || digits.find_first_not_of("0123456789") != std::string::npos)
    return std::nullopt;
  return static_cast<std::size_t>(std::stoul(digits));
}

// Why `path` is not "key(.key|[N])*", or "" when it is.
std::string PathSyntaxError(const std::string& path) {
  if (path.empty()) return "an empty path";
  std::size_t i = 0;
  bool after_key_or_index = false;
  while (i < path.size()) {
    if (path[i] == '[') {
      const std::size_t close = path.find(']', i);
      if (close == std::string::npos) return "'[' at byte " + std::to_string(i) + " is never closed";
      if (!ParseIndex(path, i, close))
        return "'" + path.substr(i, close - i + 1) + "' at byte " + std::to_string(i) + " is not an index [0-9]+";
      i = close + 1;
    } else {
      if (after_key_or_index) {
        if (path[i] != '.')
          return "'" + std::string(1, path[i]) + "' at byte " + std::to_string(i) + ": expected '.' or '['";
        ++i;
      }
      const std::size_t end = std::min(path.find_first_of(".[]", i), path.size());
      if (end == i) return "an empty key at byte " + std::to_string(i);
      i = end;
    }
    after_key_or_index = true;
  }
  return "";
}

}  // namespace

const nlohmann::json* FindPath(const nlohmann::json& j, const std::string& path) {
  const nlohmann::json* cur = &j;
  std::size_t i = 0;
  while (i < path.size()) {
    if (path[i] == '.') {
      ++i;
      continue;
    }
    if (path[i] == '[') {
      const std::size_t close = path.find(']', i);
      if (close == std::string::npos) return nullptr;
      const std::optional<std::size_t> idx = ParseIndex(path, i, close);
      if (!idx || !cur->is_array() || *idx >= cur->size()) return nullptr;
      cur = &(*cur)[*idx];
      i = close + 1;
      continue;
    }
    const std::size_t end = path.find_first_of(".[", i);
    const std::string key = path.substr(i, end == std::string::npos ? std::string::npos : end - i);
    if (!cur->is_object() || !cur->contains(key)) return nullptr;
    cur = &(*cur)[key];
    i = end == std::string::npos ? path.size() : end;
  }
  return cur;
}

namespace {

bool IsFiniteNumber(const nlohmann::json& v) { return v.is_number() && std::isfinite(v.get<double>()); }

// Throws ReferenceError unless check `c` (the i-th) has a path and exactly one
// kind of condition with well-formed values.
void ValidateCheck(const nlohmann::json& c, std::size_t i) {
  const std::string where = "checks[" + std::to_string(i) + "]";
  if (!c.is_object()) throw ReferenceError(where + ": expected an object, got " + ShortDump(c));
  if (!c.contains("path") || !c["path"].is_string()) throw ReferenceError(where + ": no string 'path'");
  const std::string at = where + " (" + c["path"].get<std::string>() + ")";
  if (const std::string bad = PathSyntaxError(c["path"].get<std::string>()); !bad.empty())
    throw ReferenceError(at + ": 'path': " + bad);
  for (const auto& [key, v] : c.items())
    if (key != "path" && key != "why" && key != "equals" && key != "value" && key != "tol" && key != "min" &&
        key != "max" && key != "tol_why")
      throw ReferenceError(at + ": unknown key '" + key + "'; known: path, equals, value, tol, tol_why, min, max, why");
  const int kinds = int(c.contains("equals")) + int(c.contains("value")) + int(c.contains("min") || c.contains("max"));
  if (kinds == 0) throw ReferenceError(at + ": the check has no condition (equals, value with tol, min or max)");
  if (kinds > 1) throw ReferenceError(at + ": give one kind of condition: equals, value with tol, or min/max");
  for (const char* key : {"min", "max", "value"})
    if (c.contains(key) && !IsFiniteNumber(c[key])) throw ReferenceError(at + ": '" + key + "' = " + ShortDump(c[key]) + " is not a finite number");
  if (c.contains("tol") && !c.contains("value")) throw ReferenceError(at + ": 'tol' without 'value'");
  if (c.contains("value")) {
    if (!c.contains("tol") || !IsFiniteNumber(c["tol"]) || c["tol"].get<double>() < 0.0)
      throw ReferenceError(at + ": a 'value' check needs a finite 'tol' >= 0");
    const double value = c["value"].get<double>(), tol = c["tol"].get<double>();
    if (value != 0.0 && tol >= std::abs(value) && !c.contains("tol_why"))
      throw ReferenceError(at + ": tol " + ShortDump(c["tol"]) + " is as wide as the value " + ShortDump(c["value"]) +
                           " it guards; narrow it (the spread over seeds) or say why in 'tol_why'");
  }
  if (c.contains("min") && c.contains("max") && c["min"].get<double>() > c["max"].get<double>())
    throw ReferenceError(at + ": min " + ShortDump(c["min"]) + " > max " + ShortDump(c["max"]));
}

}  // namespace

std::vector<std::string> CheckResults(const nlohmann::json& results, const nlohmann::json& reference) {
  if (!reference.is_object() || !reference.contains("checks") || !reference["checks"].is_array() ||
      reference["checks"].empty())
    throw ReferenceError("the reference has no non-empty 'checks' list");
  for (std::size_t i = 0; i < reference["checks"].size(); ++i) ValidateCheck(reference["checks"][i], i);
  std::vector<std::string> failures;
  for (const auto& c : reference["checks"]) {
    const std::string path = c["path"];
    const nlohmann::json* v = FindPath(results, path);
    std::ostringstream why;
    if (!v) {
      failures.push_back(path + ": missing from the results");
      continue;
    }
    if (c.contains("equals")) {
      if (*v != c["equals"]) why << path << " = " << ShortDump(*v) << ", expected " << ShortDump(c["equals"]);
    } else if (c.contains("value")) {
      if (!v->is_number()) why << path << " = " << ShortDump(*v) << " is not a number";
      else if (std::abs(v->get<double>() - c["value"].get<double>()) > c["tol"].get<double>())
        why << path << " = " << v->get<double>() << ", expected " << c["value"].get<double>() << " +- "
            << c["tol"].get<double>();
    }
    if (why.str().empty() && c.contains("min") && (!v->is_number() || v->get<double>() < c["min"].get<double>()))
      why << path << " = " << ShortDump(*v) << ", expected >= " << ShortDump(c["min"]);
    if (why.str().empty() && c.contains("max") && (!v->is_number() || v->get<double>() > c["max"].get<double>()))
      why << path << " = " << ShortDump(*v) << ", expected <= " << ShortDump(c["max"]);
    if (!why.str().empty()) failures.push_back(why.str());
  }
  return failures;
}

}  // namespace waco::runner

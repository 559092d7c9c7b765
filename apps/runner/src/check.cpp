#include "waco/runner/check.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace waco::runner {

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
      const std::size_t idx = std::stoul(path.substr(i + 1, close - i - 1));
      if (!cur->is_array() || idx >= cur->size()) return nullptr;
      cur = &(*cur)[idx];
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

std::vector<std::string> CheckResults(const nlohmann::json& results, const nlohmann::json& reference) {
  if (!reference.contains("checks") || !reference["checks"].is_array())
    throw std::invalid_argument("reference has no 'checks' list");
  std::vector<std::string> failures;
  for (const auto& c : reference["checks"]) {
    if (!c.contains("path")) throw std::invalid_argument("a check without 'path': " + c.dump());
    const std::string path = c["path"];
    const nlohmann::json* v = FindPath(results, path);
    std::ostringstream why;
    if (!v) {
      failures.push_back(path + ": missing from the results");
      continue;
    }
    if (c.contains("equals")) {
      if (*v != c["equals"]) why << path << " = " << v->dump() << ", expected " << c["equals"].dump();
    } else if (c.contains("value")) {
      if (!v->is_number()) why << path << " = " << v->dump() << " is not a number";
      else if (std::abs(v->get<double>() - c["value"].get<double>()) > c.value("tol", 0.0))
        why << path << " = " << v->get<double>() << ", expected " << c["value"].get<double>() << " +- "
            << c.value("tol", 0.0);
    }
    if (why.str().empty() && c.contains("min") && (!v->is_number() || v->get<double>() < c["min"].get<double>()))
      why << path << " = " << v->dump() << ", expected >= " << c["min"].dump();
    if (why.str().empty() && c.contains("max") && (!v->is_number() || v->get<double>() > c["max"].get<double>()))
      why << path << " = " << v->dump() << ", expected <= " << c["max"].dump();
    if (!why.str().empty()) failures.push_back(why.str());
  }
  return failures;
}

}  // namespace waco::runner

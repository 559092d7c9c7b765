#pragma once
// Scenario regression: compares a run's results.json with a committed reference
// of expected figures and tolerances (scenarios/reference/<name>.json).
//
// A reference lists checks on paths into the results ("a.b[2].c"):
//   {"path": P, "equals": V}             exact (numbers, strings, booleans)
//   {"path": P, "value": X, "tol": T}    |result - X| <= T
//   {"path": P, "min": A} / {"max": B}   bounds
// See docs/testing.md for how to update a reference.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace waco::runner {

// Returns one line per failed check (empty: all passed). Throws
// std::invalid_argument for a malformed reference.
std::vector<std::string> CheckResults(const nlohmann::json& results, const nlohmann::json& reference);

// Looks up "a.b[2].c"; nullptr when absent.
const nlohmann::json* FindPath(const nlohmann::json& j, const std::string& path);

}  // namespace waco::runner

#pragma once
// Scenario regression: compares a run's results.json with a committed reference
// of expected figures and tolerances (scenarios/reference/<name>.json).
//
// A reference lists checks on paths into the results ("a.b[2].c"):
//   {"path": P, "equals": V}             exact (numbers, strings, booleans)
//   {"path": P, "value": X, "tol": T}    |result - X| <= T
//   {"path": P, "min": A} / {"max": B}   bounds (either or both)
// plus an optional "why". A check needs exactly one kind of condition; a
// tolerance as wide as the value it guards (tol >= |value|, value != 0) must say
// why in "tol_why". Anything else is a malformed reference (ReferenceError).
// See docs/testing.md for how to update a reference.

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace waco::runner {

// A malformed reference: the message names the check (its index and path).
class ReferenceError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Returns one line per failed check (empty: all passed). Throws ReferenceError
// for a malformed reference before comparing anything.
std::vector<std::string> CheckResults(const nlohmann::json& results, const nlohmann::json& reference);

// Looks up "a.b[2].c"; nullptr when absent.
const nlohmann::json* FindPath(const nlohmann::json& j, const std::string& path);

}  // namespace waco::runner

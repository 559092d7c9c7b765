#pragma once
// The search space: every parameter mapped to [0, 1] (the optimizer's
// coordinates). Linear: u = (v - min) / (max - min). Log: the same in log space,
// u = (ln v - ln min) / (ln max - ln min), so equal steps in u are equal factors
// in v. Values outside [0, 1] are clamped first (an optimizer may step a hair
// past its bounds).
//
// Threads: pure functions.

#include <string>
#include <vector>

#include "waco/tune/tuning.hpp"

namespace waco::tune {

double ToReal(const Parameter& p, double u);
double ToNormalized(const Parameter& p, double value);
std::vector<double> ToReal(const std::vector<Parameter>& ps, const std::vector<double>& u);

// The normalized starting point: each parameter's `initial`, else 0.5.
std::vector<double> InitialPoint(const std::vector<Parameter>& ps);

// A value as an override writes it: the shortest text that reads back as the
// same double ("0.1", "12.500000000000002").
std::string ValueText(double value);
// "path=value" for each parameter at the normalized point `u`.
std::vector<std::string> OverridesFor(const std::vector<Parameter>& ps, const std::vector<double>& u);
// "path=value" for each parameter with the real `values` as given (not clamped
// to the bounds: a baseline may lie outside them).
std::vector<std::string> OverridesForValues(const std::vector<Parameter>& ps, const std::vector<double>& values);

}  // namespace waco::tune

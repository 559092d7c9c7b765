#pragma once
// Text of the run report: HTML escaping and numbers as the page prints them.

#include <string>

namespace waco::runner::report {

// `s` with & < > " ' escaped, safe in HTML text and attribute values.
std::string Esc(const std::string& s);
// `v` with `decimals` decimals; "-0.0" prints as "0.0"; non-finite as an em dash.
std::string Fmt(double v, int decimals);
// Compact number for tables: integers as such, else about four significant digits.
std::string FmtAuto(double v);

}  // namespace waco::runner::report

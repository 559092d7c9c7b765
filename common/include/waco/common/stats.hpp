#pragma once
// Summary statistics, one definition for every figure the project reports
// (results.json, benchmarks, the report).
//
// Percentile(v, p), p in [0, 1]: linear interpolation between the two nearest
// order statistics (Hyndman and Fan's type 7, numpy's default): with x sorted and
// h = (n - 1) p, the value is x[floor h] + (h - floor h) (x[floor h + 1] - x[floor h]).
// So p = 0 is the minimum, p = 1 the maximum, p = 0.5 the median (the mean of the
// two middle values for an even count). Empty input gives NaN (JSON null: "no
// data", never a made-up 0). NaN entries are a caller's bug and throw.

#include <cstddef>
#include <vector>

namespace waco::common {

// Throws std::invalid_argument for p outside [0, 1] or a NaN in v.
double Percentile(std::vector<double> v, double p);
inline double Median(std::vector<double> v) { return Percentile(std::move(v), 0.5); }
// Arithmetic mean; NaN for empty input.
double Mean(const std::vector<double>& v);
// Largest value; NaN for empty input.
double Max(const std::vector<double>& v);

// The usual summary of a timing or error series.
struct Summary {
  std::size_t count = 0;
  double mean = 0.0, median = 0.0, p95 = 0.0, p99 = 0.0, max = 0.0;   // NaN when count == 0
};
Summary Summarize(const std::vector<double>& v);

}  // namespace waco::common

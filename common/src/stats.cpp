#include "waco/common/stats.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace waco::common {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void RequireNoNaN(const std::vector<double>& v) {
  for (double x : v)
    if (std::isnan(x)) throw std::invalid_argument("statistics of a series that holds NaN");
}

// Type-7 percentile of an already sorted, non-empty series.
double SortedPercentile(const std::vector<double>& x, double p) {
  const double h = p * static_cast<double>(x.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(h));
  if (lo + 1 >= x.size()) return x.back();
  return x[lo] + (h - static_cast<double>(lo)) * (x[lo + 1] - x[lo]);
}

}  // namespace

double Percentile(std::vector<double> v, double p) {
  if (!(p >= 0.0 && p <= 1.0)) throw std::invalid_argument("percentile p = " + std::to_string(p) + ": must be in [0, 1]");
  RequireNoNaN(v);
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  return SortedPercentile(v, p);
}

double Mean(const std::vector<double>& v) {
  if (v.empty()) return kNaN;
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

double Max(const std::vector<double>& v) {
  if (v.empty()) return kNaN;
  return *std::max_element(v.begin(), v.end());
}

Summary Summarize(const std::vector<double>& v) {
  RequireNoNaN(v);
  Summary s;
  s.count = v.size();
  if (v.empty()) {
    s.mean = s.median = s.p95 = s.p99 = s.max = kNaN;
    return s;
  }
  std::vector<double> x = v;
  std::sort(x.begin(), x.end());
  s.mean = Mean(x);
  s.median = SortedPercentile(x, 0.5);
  s.p95 = SortedPercentile(x, 0.95);
  s.p99 = SortedPercentile(x, 0.99);
  s.max = x.back();
  return s;
}

}  // namespace waco::common

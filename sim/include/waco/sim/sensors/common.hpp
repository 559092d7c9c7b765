#pragma once
// Shared pieces of the sensor models.

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

namespace waco::sim {

// Time windows [start, end) in which a sensor delivers nothing (cable pulled,
// driver restart): scenario-injected dropouts.
using DropoutWindows = std::vector<std::array<double, 2>>;

inline bool InDropout(const DropoutWindows& w, double t_s) {
  for (const auto& d : w)
    if (t_s >= d[0] && t_s < d[1]) return true;
  return false;
}

inline void ValidateDropouts(const DropoutWindows& w, const char* field) {
  for (std::size_t i = 0; i < w.size(); ++i)
    if (!(w[i][1] > w[i][0]) || w[i][0] < 0)
      throw std::invalid_argument(std::string(field) + "[" + std::to_string(i) + "] = [" + std::to_string(w[i][0]) +
                                  ", " + std::to_string(w[i][1]) + "]: must be [start, end) with 0 <= start < end");
}

// True when `rate_hz` ticks fall exactly on physics steps of `dt_s`.
inline bool DividesPhysicsRate(double rate_hz, double dt_s) {
  const double steps = 1.0 / (rate_hz * dt_s);
  return steps >= 1.0 - 1e-9 && std::abs(steps - std::round(steps)) < 1e-6;
}

}  // namespace waco::sim

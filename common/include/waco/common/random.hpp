#pragma once
// Seeded random streams. There is no global generator: a scenario's seed derives
// one independent stream per consumer (per sensor, per planner) by name, so adding
// a consumer never shifts another's draws. The normal deviate is computed here
// (Marsaglia-Tsang ziggurat, exact Gaussian, ~5x faster than Box-Muller; the
// LiDAR draws 288,000 of them per simulated second) rather than by
// std::normal_distribution, so draws do not depend on the standard library.

#include <cstdint>
#include <random>
#include <string_view>

namespace waco::common {

// Mixes a seed with a stream name (FNV-1a of the name, then splitmix64).
std::uint64_t DeriveSeed(std::uint64_t seed, std::string_view stream_name);

class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0) : engine_(seed) {}
  Rng(std::uint64_t seed, std::string_view stream_name) : engine_(DeriveSeed(seed, stream_name)) {}

  // Uniform in [0, 1).
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Standard normal deviate.
  double Normal();
  double Normal(double mean, double sigma) { return mean + sigma * Normal(); }
  std::uint64_t NextU64() { return engine_(); }
  // Uniform integer in [0, n).
  std::uint64_t Below(std::uint64_t n) { return n ? NextU64() % n : 0; }

 private:
  std::mt19937_64 engine_;
};

// A stateless hash of integers to [0, 1), for spatial noise fields (roughness).
double HashToUnit(std::uint64_t seed, std::int64_t a, std::int64_t b, std::int64_t c);

}  // namespace waco::common

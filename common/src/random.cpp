#include "waco/common/random.hpp"

#include <cmath>

namespace waco::common {

namespace {
std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
}  // namespace

std::uint64_t DeriveSeed(std::uint64_t seed, std::string_view name) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : name) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return SplitMix64(seed ^ SplitMix64(h));
}

namespace {

// Marsaglia & Tsang (2000), "The Ziggurat Method for Generating Random
// Variables", 128 layers.
struct ZigguratTables {
  std::uint32_t kn[128];
  double wn[128];
  double fn[128];
  ZigguratTables() {
    const double m1 = 2147483648.0;
    const double vn = 9.91256303526217e-3;
    double dn = 3.442619855899, tn = dn;
    const double q = vn / std::exp(-0.5 * dn * dn);
    kn[0] = static_cast<std::uint32_t>((dn / q) * m1);
    kn[1] = 0;
    wn[0] = q / m1;
    wn[127] = dn / m1;
    fn[0] = 1.0;
    fn[127] = std::exp(-0.5 * dn * dn);
    for (int i = 126; i >= 1; --i) {
      dn = std::sqrt(-2.0 * std::log(vn / dn + std::exp(-0.5 * dn * dn)));
      kn[i + 1] = static_cast<std::uint32_t>((dn / tn) * m1);
      tn = dn;
      fn[i] = std::exp(-0.5 * dn * dn);
      wn[i] = dn / m1;
    }
  }
};

const ZigguratTables& Tables() {
  static const ZigguratTables t;
  return t;
}

}  // namespace

double Rng::Normal() {
  const ZigguratTables& z = Tables();
  constexpr double kR = 3.442619855899;
  for (;;) {
    const auto hz = static_cast<std::int32_t>(static_cast<std::uint32_t>(engine_() >> 32));
    const int iz = hz & 127;
    const std::int64_t ahz = hz < 0 ? -static_cast<std::int64_t>(hz) : hz;
    if (ahz < z.kn[iz]) return hz * z.wn[iz];
    // Slow path (~2% of draws): the base strip's tail or a wedge.
    const double x = hz * z.wn[iz];
    if (iz == 0) {
      double xt, y;
      do {
        xt = -std::log(1.0 - Uniform()) / kR;
        y = -std::log(1.0 - Uniform());
      } while (y + y < xt * xt);
      return hz > 0 ? kR + xt : -kR - xt;
    }
    if (z.fn[iz] + Uniform() * (z.fn[iz - 1] - z.fn[iz]) < std::exp(-0.5 * x * x)) return x;
  }
}

double HashToUnit(std::uint64_t seed, std::int64_t a, std::int64_t b, std::int64_t c) {
  std::uint64_t h = SplitMix64(seed);
  h = SplitMix64(h ^ static_cast<std::uint64_t>(a));
  h = SplitMix64(h ^ static_cast<std::uint64_t>(b));
  h = SplitMix64(h ^ static_cast<std::uint64_t>(c));
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

}  // namespace waco::common

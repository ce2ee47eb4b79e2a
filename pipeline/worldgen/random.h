// A seeded random source whose numbers are the same on every platform and standard library:
// std::mt19937_64's output is fixed by the standard, the distributions on top of it are not, so
// the uniform and normal draws here are written out.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace gw::worldgen {

inline constexpr double kPi = 3.14159265358979323846;

class SeededRandom {
 public:
  explicit SeededRandom(std::uint64_t seed) : engine_(seed) {}

  // Uniform in [0, 1) from the top 53 bits.
  double unit() { return static_cast<double>(engine_() >> 11) * (1.0 / 9007199254740992.0); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * unit(); }
  // Uniform integer in [lo, hi].
  int integer(int lo, int hi) {
    return lo + static_cast<int>(unit() * static_cast<double>(hi - lo + 1));
  }
  bool chance(double p) { return unit() < p; }
  // Standard normal by Box-Muller (both values used, in order).
  double normal() {
    if (hasSpare_) {
      hasSpare_ = false;
      return spare_;
    }
    double u = unit();
    while (u <= 0) u = unit();
    const double v = unit();
    const double r = std::sqrt(-2.0 * std::log(u));
    spare_ = r * std::sin(2.0 * kPi * v);
    hasSpare_ = true;
    return r * std::cos(2.0 * kPi * v);
  }
  double normal(double sigma) { return sigma * normal(); }

 private:
  std::mt19937_64 engine_;
  bool hasSpare_ = false;
  double spare_ = 0;
};

}  // namespace gw::worldgen

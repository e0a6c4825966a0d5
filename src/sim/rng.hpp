#pragma once
// Counter-based random numbers: every draw is a pure function of (seed, stream, indices), so a
// frame's noise does not depend on which thread computed which ray, or on the frames before it.
// Hand-written instead of <random> because the standard distributions are not specified
// bit-for-bit across library versions, and "same seed, same bytes" must hold everywhere.
#include <cmath>
#include <cstdint>
#include <numbers>

namespace debias::sim::rng {

inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

inline std::uint64_t hash(std::uint64_t a, std::uint64_t b) { return splitmix64(a ^ splitmix64(b)); }
inline std::uint64_t hash(std::uint64_t a, std::uint64_t b, std::uint64_t c) { return hash(hash(a, b), c); }
inline std::uint64_t hash(std::uint64_t a, std::uint64_t b, std::uint64_t c, std::uint64_t d) {
  return hash(hash(a, b, c), d);
}

/// A small sequential generator seeded from a hash (for per-object or per-ray streams).
class Stream {
 public:
  explicit Stream(std::uint64_t key) : state_(key) {}
  std::uint64_t next() { return splitmix64(state_++); }
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Standard normal (Box-Muller; one value per call keeps the stream position simple).
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }
  bool chance(double p) { return uniform() < p; }

 private:
  std::uint64_t state_;
};

/// Cell key for a signed integer grid coordinate.
inline std::uint64_t cell_key(std::int64_t ix, std::int64_t iy) {
  return hash(static_cast<std::uint64_t>(ix) * 0x8CB92BA72F3D8DD7ULL, static_cast<std::uint64_t>(iy));
}

}  // namespace debias::sim::rng

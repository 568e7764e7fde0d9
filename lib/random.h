#pragma once
// A small, portable, seeded random generator: xoshiro256++ seeded through splitmix64, with
// uniform and Gaussian draws. emadiag never uses a global or time-based seed: every draw comes from
// an Rng passed explicitly, so one seed gives the same bytes on every platform.
#include <cmath>
#include <cstdint>
#include <string_view>

namespace emadiag {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) {
    for (auto& word : s_) word = splitmix64(seed);
  }

  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[0] + s_[3], 23) + s_[0];
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  /// Uniform on [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer on [lo, hi].
  long uniform_int(long lo, long hi) {
    return lo + static_cast<long>(uniform() * static_cast<double>(hi - lo + 1));
  }
  /// Standard normal, by the ziggurat method (Marsaglia & Tsang 2000, 128 layers): one uniform
  /// draw and a table look-up for 98.8 % of samples, no transcendental function on that path.
  double normal();

  /// A child generator whose stream depends only on this seed and `label` (FNV-1a hashed), so that
  /// independent parts (a sensor, a scenario) draw the same numbers whatever else runs.
  static Rng derive(std::uint64_t seed, std::string_view label) {
    return Rng(seed ^ (fnv1a(label) * 0x9E3779B97F4A7C15ull));
  }
  /// 64-bit FNV-1a of a text: stable across platforms (labels, cache keys).
  static std::uint64_t fnv1a(std::string_view text) {
    std::uint64_t h = 1469598103934665603ull;
    for (char c : text) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
    return h;
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  static std::uint64_t splitmix64(std::uint64_t& x) {
    std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  std::uint64_t s_[4];
};

}  // namespace emadiag

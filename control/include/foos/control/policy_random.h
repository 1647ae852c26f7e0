// The players' random numbers: SplitMix64 with its own uniform and normal draws, so a seed gives
// the same game on every platform (std distributions differ between standard libraries).
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>

namespace foos::control {

class PolicyRandom {
 public:
  explicit PolicyRandom(uint64_t seed = 0) : state_(seed) {}
  void seed(uint64_t seed) { state_ = seed; }

  uint64_t next() {
    uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  // [0, 1)
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Standard normal (Box-Muller; one draw per call keeps the stream simple to follow).
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }
  double normal(double mean, double stddev) { return mean + stddev * normal(); }
  bool chance(double p) { return uniform() < p; }

 private:
  uint64_t state_;
};

// A child seed for part `index` of something seeded with `seed` (rod policies of one player).
inline uint64_t derive_seed(uint64_t seed, uint64_t index) {
  PolicyRandom r(seed ^ (0xd1b54a32d192ed03ull * (index + 1)));
  return r.next();
}

}  // namespace foos::control

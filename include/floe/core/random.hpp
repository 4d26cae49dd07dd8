// Deterministic random numbers for simulation and terrain generation.
//
// std::mt19937_64 is fully specified by the C++ standard, but the standard
// distributions (uniform_real_distribution, normal_distribution) are not: a
// different library may turn the same engine output into different numbers.
// floe therefore draws from the engine directly:
//   uniform()  = (engine() >> 11) * 2^-53                   in [0, 1)
//   normal()   = Box-Muller on two uniforms, both outputs used in turn:
//                n1 = sqrt(-2 ln u1) cos(2 pi u2), n2 = sqrt(-2 ln u1) sin(2 pi u2),
//                u1 = 1 - uniform() in (0, 1] so that ln u1 is finite.
// The results depend only on the seed and on the order of the calls.
//
// derive_seed(run_seed, "name") gives each consumer (a sensor, the terrain)
// its own stream from the run's one seed: SplitMix64 over the seed and an
// FNV-1a hash of the name, so adding a consumer does not shift the others.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <string_view>

namespace floe::core {

// SplitMix64 finaliser (Steele, Lea, Flood 2014): a bijective 64-bit mixer.
inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

inline std::uint64_t derive_seed(std::uint64_t run_seed, std::string_view name) {
  std::uint64_t h = 0xCBF29CE484222325ULL;  // FNV-1a 64-bit offset basis
  for (const char c : name) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001B3ULL;  // FNV-1a 64-bit prime
  }
  return splitmix64(run_seed ^ splitmix64(h));
}

class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0) : engine_(seed) {}

  std::uint64_t next() { return engine_(); }
  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  // Standard normal N(0, 1).
  double normal() {
    if (have_spare_) {
      have_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - uniform();
    const double u2 = uniform();
    const double radius = std::sqrt(-2.0 * std::log(u1));
    const double angle = 2.0 * 3.14159265358979323846 * u2;
    spare_ = radius * std::sin(angle);
    have_spare_ = true;
    return radius * std::cos(angle);
  }
  // N(mean, std^2); std == 0 still consumes a draw so call order stays fixed.
  double normal(double mean, double std) { return mean + std * normal(); }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool have_spare_ = false;
};

}  // namespace floe::core

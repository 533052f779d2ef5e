#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <string_view>

namespace guidedrl {

// SplitMix64 finaliser: a well-mixed 64-bit value from any 64-bit input.
inline uint64_t mix_seed(uint64_t value) {
  value += 0x9e3779b97f4a7c15ULL;
  value = (value ^ (value >> 30)) * 0xbf58476d1ce4e5b9ULL;
  value = (value ^ (value >> 27)) * 0x94d049bb133111ebULL;
  return value ^ (value >> 31);
}

// An independent seed for one named stream of a run ("agent", "env", "eval", ...), so that
// adding a consumer of randomness does not shift the others.
inline uint64_t derive_seed(uint64_t base, std::string_view stream) {
  uint64_t hash = 1469598103934665603ULL;  // FNV-1a over the stream name
  for (char c : stream) hash = (hash ^ static_cast<unsigned char>(c)) * 1099511628211ULL;
  return mix_seed(base ^ mix_seed(hash));
}

// Uniform in [0, 1) from the top 53 bits of one draw: unlike the std:: distributions, the same
// draws on every standard library.
inline double unit_draw(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

// Box-Muller: radius * cos(angle) and radius * sin(angle) are independent standard normals for
// u1 in (0, 1] (log u1 finite) and u2 in [0, 1).
struct PolarNormal {
  double radius, angle;
};
inline PolarNormal box_muller(double u1, double u2) {
  return {std::sqrt(-2.0 * std::log(u1)), 2.0 * M_PI * u2};
}

}  // namespace guidedrl

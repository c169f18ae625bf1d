#include "core/tensor/random.h"

#include <cmath>

namespace up {

uint64_t splitmix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

Rng::Rng(uint64_t seed, uint64_t stream) : state_(splitmix64(seed)), increment_(splitmix64(stream) | 1ULL) {}

// A 64-bit Weyl sequence passed through splitmix64: simple, fast and statistically fine for
// initialisation, shuffling and synthetic data.
uint64_t Rng::next_u64() {
  state_ += increment_;
  return splitmix64(state_);
}

float Rng::uniform() { return static_cast<float>(next_u64() >> 40) * (1.0f / 16777216.0f); }

float Rng::uniform(float low, float high) { return low + (high - low) * uniform(); }

float Rng::normal() {
  const double u1 = (static_cast<double>(next_u64() >> 11) + 1.0) * (1.0 / 9007199254740992.0);
  const double u2 = static_cast<double>(next_u64() >> 11) * (1.0 / 9007199254740992.0);
  return static_cast<float>(std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2));
}

uint64_t Rng::below(uint64_t bound) {
  // Lemire's nearly-divisionless method would be faster; rejection keeps it exactly uniform.
  const uint64_t limit = ~0ULL - (~0ULL % bound);
  uint64_t x;
  do x = next_u64();
  while (x >= limit);
  return x % bound;
}

float counter_uniform(uint64_t seed, uint64_t counter) {
  const uint64_t h = splitmix64(splitmix64(seed) ^ counter);
  return static_cast<float>(h >> 40) * (1.0f / 16777216.0f);
}

}  // namespace up

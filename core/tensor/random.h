// A small, explicitly seeded random generator whose whole state is two 64-bit words, so it can
// be checkpointed and restored exactly (storage/ saves state()).
//
// Streams: Rng(seed, stream) gives independent sequences for the same seed (e.g. one per rank or
// per purpose). counter_uniform() is a stateless hash of (seed, counter) for things that must be
// reproducible per step without carrying state, such as dropout masks.
#pragma once

#include <array>
#include <cstdint>

namespace up {

uint64_t splitmix64(uint64_t x);  // one round of the splitmix64 finaliser (a good 64-bit hash)

class Rng {
 public:
  explicit Rng(uint64_t seed = 0, uint64_t stream = 0);

  uint64_t next_u64();
  float uniform();                       // [0, 1)
  float uniform(float low, float high);  // [low, high)
  float normal();                        // standard normal (Box-Muller, one value per call)
  uint64_t below(uint64_t bound);        // uniform integer in [0, bound), bound > 0

  std::array<uint64_t, 2> state() const { return {state_, increment_}; }
  void set_state(const std::array<uint64_t, 2>& state) {
    state_ = state[0];
    increment_ = state[1];
  }

 private:
  uint64_t state_ = 0;
  uint64_t increment_ = 0;
};

// Uniform [0, 1) from a hash of (seed, counter): the same pair always gives the same value.
float counter_uniform(uint64_t seed, uint64_t counter);

}  // namespace up

#pragma once
// Seeded random sources. One seed drives every stream; the generator is
// xoshiro256** so sequences are identical on every platform and standard library.

#include <array>
#include <cstdint>

namespace cdm {

// A small, fast, portable pseudo-random generator (xoshiro256**).
class Rng {
 public:
  explicit Rng(uint64_t seed = 0) { seed_with(seed); }

  // Re-seeds the generator (splitmix64 expansion of the seed).
  void seed_with(uint64_t seed);
  // Next 64 random bits (inline: dropout masks draw it in their inner loop).
  uint64_t next() {
    const uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  // Uniform in [0, 1) with 53 bits of resolution.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  // Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Standard normal (Box-Muller, second value cached).
  double normal();
  // Uniform integer in [0, n), n > 0, without modulo bias.
  uint64_t below(uint64_t n);

  // Full generator state, for checkpoints.
  struct State {
    std::array<uint64_t, 4> s{};
    bool has_spare = false;
    double spare = 0.0;
  };
  State state() const { return {s_, has_spare_, spare_}; }
  void set_state(const State& st) {
    s_ = st.s;
    has_spare_ = st.has_spare;
    spare_ = st.spare;
  }

 private:
  static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::array<uint64_t, 4> s_{};
  bool has_spare_ = false;
  double spare_ = 0.0;
};

// Derives an independent seed for a named stream (e.g. the evaluation env)
// from a run seed.
uint64_t derive_seed(uint64_t seed, uint64_t stream);

// Seeds LibTorch's CPU (and CUDA, if present) generators.
void seed_torch(uint64_t seed);

}  // namespace cdm

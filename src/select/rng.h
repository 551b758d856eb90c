#pragma once
// Portable seeded randomness for selection: std::mt19937_64 is specified exactly by
// the standard, but std::uniform_*_distribution are not (libstdc++ and libc++ differ),
// so the same --seed gives the same frames everywhere only with our own mappings.
#include <cstdint>
#include <random>

namespace vge::select {

class Rng {
 public:
  explicit Rng(uint64_t seed) : gen_(seed) {}
  // Uniform in [0, n), n >= 1, unbiased (rejection of the short top range).
  uint64_t below(uint64_t n) {
    const uint64_t threshold = (0 - n) % n;  // 2^64 mod n
    for (;;) {
      const uint64_t r = gen_();
      if (r >= threshold) return r % n;
    }
  }
  // Uniform in [0, 1) with 53 random bits.
  double unit() { return double(gen_() >> 11) * 0x1.0p-53; }

 private:
  std::mt19937_64 gen_;
};

}  // namespace vge::select

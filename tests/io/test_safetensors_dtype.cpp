// fp16 / bf16 <-> fp32 conversions used by the safetensors reader and writer:
// exhaustive over every 16-bit pattern one way, checked against the compiler's
// own _Float16 conversion (round to nearest even) the other way.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include "runtime/dtype.h"

namespace vge {
namespace {

bool is_nan16(uint16_t h) { return (h & 0x7c00) == 0x7c00 && (h & 0x3ff) != 0; }

TEST(HalfFloat, EveryHalfWidensExactlyAndNarrowsBack) {
  for (uint32_t i = 0; i < 0x10000; ++i) {
    const uint16_t h = uint16_t(i);
    const float f = f16_to_f32(h);
    const float want = float(std::bit_cast<_Float16>(h));
    if (is_nan16(h)) {
      EXPECT_TRUE(std::isnan(f)) << std::hex << h;
      EXPECT_TRUE(is_nan16(f32_to_f16(f))) << std::hex << h;
      continue;
    }
    ASSERT_EQ(std::bit_cast<uint32_t>(f), std::bit_cast<uint32_t>(want)) << "half 0x" << std::hex << h;
    ASSERT_EQ(f32_to_f16(f), h) << "half 0x" << std::hex << h;
  }
}

TEST(HalfFloat, NarrowingRoundsToNearestEvenLikeTheCompiler) {
  const uint32_t seed = 20250901;
  std::mt19937 rng(seed);
  SCOPED_TRACE("seed " + std::to_string(seed));
  // Random bit patterns cover normals, subnormals, overflow and the ties between halves.
  auto check = [](float f) {
    const uint16_t want = std::bit_cast<uint16_t>(_Float16(f));
    ASSERT_EQ(f32_to_f16(f), want) << "float " << f << " bits 0x" << std::hex << std::bit_cast<uint32_t>(f);
  };
  for (int i = 0; i < 2'000'000; ++i) {
    const float f = std::bit_cast<float>(uint32_t(rng()));
    if (!std::isnan(f)) check(f);
  }
  // Exact ties and boundaries.
  for (float f : {65504.f, 65519.99f, 65520.f, 1e9f, -1e9f, 6.1035156e-05f, 2.9802322e-08f, 2.9802326e-08f,
                  5.9604645e-08f, 1.0f + 1.0f / 2048, 1.0f + 3.0f / 2048, std::numeric_limits<float>::infinity(),
                  -0.f, std::numeric_limits<float>::denorm_min()})
    check(f);
}

TEST(BFloat16, EveryBf16WidensExactlyAndNarrowsBack) {
  for (uint32_t i = 0; i < 0x10000; ++i) {
    const uint16_t h = uint16_t(i);
    const float f = bf16_to_f32(h);
    if (std::isnan(f)) {
      EXPECT_TRUE(std::isnan(bf16_to_f32(f32_to_bf16(f))));
      continue;
    }
    ASSERT_EQ(f32_to_bf16(f), h) << std::hex << h;
  }
}

TEST(BFloat16, NarrowingRoundsToNearestEven) {
  EXPECT_EQ(f32_to_bf16(1.0f + 1.0f / 256), 0x3f80);      // tie: down to the even 1.0
  EXPECT_EQ(f32_to_bf16(1.0f + 3.0f / 256), 0x3f82);      // tie: up to the even neighbour
  EXPECT_EQ(f32_to_bf16(1.0f + 1.5f / 256), 0x3f81);      // above the tie: up
  EXPECT_EQ(f32_to_bf16(std::numeric_limits<float>::max()), 0x7f80);  // rounds to inf, as PyTorch does
  EXPECT_TRUE(std::isnan(bf16_to_f32(f32_to_bf16(std::nanf("")))));
}

}  // namespace
}  // namespace vge

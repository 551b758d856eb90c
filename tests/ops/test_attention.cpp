// Fused attention vs the materialised double-precision reference on odd token
// counts (partial key blocks), several head sizes (16/32 of the fixtures, 64 of
// VGGT-1B, 128), frame batches and the single-batch global form.
#include <gtest/gtest.h>

#include <cmath>

#include "ops/attention.h"
#include "ops/ref/reference.h"
#include "support/gpu_fixture.h"

namespace vge::test {
namespace {

struct AttnCase {
  int64_t B, N, H, d;
};
void PrintTo(const AttnCase& c, std::ostream* os) { *os << "B" << c.B << " N" << c.N << " H" << c.H << " d" << c.d; }
std::string attn_name(const ::testing::TestParamInfo<AttnCase>& p) {
  const auto& c = p.param;
  return "B" + std::to_string(c.B) + "_N" + std::to_string(c.N) + "_H" + std::to_string(c.H) + "_d" + std::to_string(c.d);
}

class AttentionT : public ::testing::TestWithParam<AttnCase> {};

TEST_P(AttentionT, MatchesMaterialisedSoftmax) {
  const auto [B, N, H, d] = GetParam();
  const int64_t C = H * d;
  Context& ctx = context();
  // Logits spread enough that the online rescaling matters (max moves between blocks).
  auto qkv = random_floats(B * N * 3 * C, test_seed(), -2.f, 2.f);
  GuardedTensor t(ctx, {B, N, 3 * C}, &qkv), o(ctx, {B, N, C});
  Recorder rec(ctx);
  ops::attention_qkv(rec, t, H, o);
  rec.run();
  std::vector<float> want(B * N * C);
  ref::attention_qkv(qkv, B, N, H, d, 1.0f / std::sqrt(float(d)), want);
  expect_close(o.to_host(), want, 2e-6, 1e-11, attn_name({GetParam(), 0}));
  EXPECT_EQ(o.corrupted_guards() + t.corrupted_guards(), 0u);
}

INSTANTIATE_TEST_SUITE_P(Shapes, AttentionT,
                         ::testing::Values(AttnCase{1, 1, 1, 16}, AttnCase{1, 3, 2, 16}, AttnCase{3, 17, 4, 16},
                                           AttnCase{2, 33, 2, 32}, AttnCase{1, 100, 3, 64}, AttnCase{2, 9, 1, 128},
                                           AttnCase{1, 257, 2, 64}, AttnCase{4, 13, 4, 8},
                                           AttnCase{1, 41, 1, 256},  // > 32 chunks: the looped path
                                           // head_dim not a multiple of 4: zero-padded inside the op
                                           AttnCase{3, 17, 4, 5}, AttnCase{2, 9, 3, 6}, AttnCase{1, 33, 2, 1},
                                           AttnCase{2, 7, 8, 2}, AttnCase{1, 20, 1, 255}),
                         attn_name);

TEST(AttentionGlobal, TokensOfAllFramesAttendTogether) {
  // Global attention = frame attention over one batch of S*P tokens: the same
  // buffer viewed as [1, S*P, 3C] must give the reference over all tokens.
  Context& ctx = context();
  const int64_t S = 3, P = 17, H = 4, d = 16, C = H * d;
  auto qkv = random_floats(S * P * 3 * C, test_seed());
  Tensor t = Tensor::from_host(ctx, {S, P, 3 * C}, qkv.data(), "qkv");
  GuardedTensor o(ctx, {1, S * P, C});
  Recorder rec(ctx);
  ops::attention_qkv(rec, t.view().reshaped({1, S * P, 3 * C}), H, o);
  rec.run();
  std::vector<float> want(S * P * C);
  ref::attention_qkv(qkv, 1, S * P, H, d, 0.25f, want);
  expect_close(o.to_host(), want, 2e-6, 1e-11, "global");
}

TEST(AttentionErrors, RejectsBadLayouts) {
  Context& ctx = context();
  Tensor qkv(ctx, {1, 5, 30}, DType::F32, "qkv"), o(ctx, {1, 5, 10}, DType::F32, "o");
  Recorder rec(ctx);
  EXPECT_THROW(ops::attention_qkv(rec, qkv, 3, o), Error);  // C=10 not divisible by 3 heads
  Tensor wide(ctx, {1, 2, 3 * 260}, DType::F32, "wide"), wide_o(ctx, {1, 2, 260}, DType::F32, "wide_o");
  EXPECT_THROW(ops::attention_qkv(rec, wide, 1, wide_o), Error);  // head_dim 260 > 256
}

}  // namespace
}  // namespace vge::test

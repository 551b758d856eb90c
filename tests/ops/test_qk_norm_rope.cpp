// qk-norm + 2D RoPE (shaders/qk_norm_rope.comp) and its host RoPE table vs the PyTorch semantics.
#include <gtest/gtest.h>

#include <cmath>

#include "ops/qk_norm_rope.h"
#include "ops/ref/reference.h"
#include "support/gpu_fixture.h"

namespace vge::test {
namespace {

struct RopeCase {
  int64_t frames, gh, gw, heads, d;
  bool norm, rope;
};
void PrintTo(const RopeCase& c, std::ostream* os) {
  *os << c.frames << "f " << c.gh << "x" << c.gw << " H" << c.heads << " d" << c.d << (c.norm ? " norm" : "") << (c.rope ? " rope" : "");
}
std::string rope_name(const ::testing::TestParamInfo<RopeCase>& p) {
  const auto& c = p.param;
  return "F" + std::to_string(c.frames) + "_g" + std::to_string(c.gh) + "x" + std::to_string(c.gw) + "_H" +
         std::to_string(c.heads) + "_d" + std::to_string(c.d) + (c.norm ? "_norm" : "") + (c.rope ? "_rope" : "");
}

class QkNormRope : public ::testing::TestWithParam<RopeCase> {};

TEST_P(QkNormRope, MatchesPyTorchSemantics) {
  const auto c = GetParam();
  const int64_t special = 5, P = special + c.gh * c.gw, tokens = c.frames * P, C = c.heads * c.d;
  const uint32_t seed = test_seed();
  Context& ctx = context();
  auto qkv = random_floats(tokens * 3 * C, seed, -2.f, 2.f);
  auto qn = random_floats(2 * c.d, seed + 1), kn = random_floats(2 * c.d, seed + 2);
  const int64_t max_pos = std::max(c.gh, c.gw) + 1;
  auto table = ops::rope_table(c.d, max_pos, 100.f);
  GuardedTensor t(ctx, {tokens, 3 * C}, &qkv), q(ctx, {2 * c.d}, &qn), k(ctx, {2 * c.d}, &kn), r(ctx, {int64_t(table.size())}, &table);
  Recorder rec(ctx);
  const TensorView qv = q.view(), kv = k.view(), rv = r.view();
  ops::qk_norm_rope(rec, t, c.heads, c.norm ? &qv : nullptr, c.norm ? &kv : nullptr, 1e-5f, c.rope ? &rv : nullptr,
                    max_pos, {P, special, c.gw});
  rec.run();
  auto want = qkv;
  ref::qk_norm_rope(want, tokens, c.heads, c.d, c.norm ? std::span<const float>(qn) : std::span<const float>(),
                    c.norm ? std::span<const float>(kn) : std::span<const float>(), 1e-5f, c.rope, 100.f, P, special, c.gw);
  expect_close(t.to_host(), want, 3e-6, 1e-12, rope_name({c, 0}));
  EXPECT_EQ(t.corrupted_guards(), 0u);
}

INSTANTIATE_TEST_SUITE_P(Shapes, QkNormRope,
                         ::testing::Values(RopeCase{3, 3, 4, 4, 16, true, true}, RopeCase{1, 37, 37, 2, 64, true, true},
                                           RopeCase{2, 5, 3, 3, 32, false, true}, RopeCase{2, 2, 7, 2, 16, true, false},
                                           RopeCase{1, 1, 1, 1, 8, true, true},
                                           // head_dim % 16 == 0 runs the vec4 kernel (all the above but d = 8),
                                           // d = 48: quarters of 3 vec4s; d = 20: the float kernel, no RoPE
                                           RopeCase{2, 3, 5, 3, 48, true, true}, RopeCase{1, 4, 3, 2, 20, true, false},
                                           RopeCase{1, 2, 2, 2, 64, false, true}),
                         rope_name);

TEST(RopeTable, SpecialTokensAreUnrotated) {
  auto t = ops::rope_table(16, 4, 100.f);
  const int64_t dim = 8;
  for (int64_t j = 0; j < dim; ++j) {
    EXPECT_EQ(t[j], 1.f);            // cos(0)
    EXPECT_EQ(t[4 * dim + j], 0.f);  // sin(0)
  }
  // Channel j and j + dim/2 share the angle; the first frequency is 1 (100^0).
  EXPECT_FLOAT_EQ(t[1 * dim + 0], std::cos(1.f));
  EXPECT_FLOAT_EQ(t[1 * dim + 4], std::cos(1.f));
  EXPECT_FLOAT_EQ(t[1 * dim + 1], std::cos(1.f / std::pow(100.f, 0.25f)));
}

}  // namespace
}  // namespace vge::test

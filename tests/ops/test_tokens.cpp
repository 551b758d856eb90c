// The small ViT plumbing kernels vs their CPU definitions: qk-norm + 2D RoPE,
// the normalised patch-embed im2col (checked as a whole conv through the GEMM),
// token assembly, strided copies and the camera head's adaLN modulation.
#include <gtest/gtest.h>

#include <cmath>

#include "ops/adaln.h"
#include "ops/attention_prep.h"
#include "ops/elementwise.h"
#include "ops/gemm.h"
#include "ops/ref/reference.h"
#include "ops/tokens.h"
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
                                           RopeCase{1, 1, 1, 1, 8, true, true}),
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

TEST(PatchEmbed, Im2colPlusGemmEqualsNormalisedConv) {
  Context& ctx = context();
  const int64_t F = 2, H = 42, W = 56, k = 14, C = 33;
  const uint32_t seed = test_seed();
  auto img = random_floats(F * 3 * H * W, seed, 0.f, 1.f), w = random_floats(C * 3 * k * k, seed + 1),
       b = random_floats(C, seed + 2);
  const std::array<float, 3> mean{0.485f, 0.456f, 0.406f}, sd{0.229f, 0.224f, 0.225f};
  const int64_t rows = F * (H / k) * (W / k);
  GuardedTensor images(ctx, {F, 3, H, W}, &img), col(ctx, {rows, 3 * k * k}), wt(ctx, {C, 3 * k * k}, &w), bt(ctx, {C}, &b),
      out(ctx, {rows, C});
  Recorder rec(ctx);
  ops::patch_im2col(rec, images, k, mean, sd, col);
  const TensorView bv = bt.view();
  ops::linear(rec, col, wt, &bv, out);
  rec.run();
  std::vector<float> want(rows * C);
  ref::patch_embed_conv(img, F, H, W, k, w, b, C, mean.data(), sd.data(), want);
  expect_close(out.to_host(), want, 5e-5, 1e-11, "patch embed");
  EXPECT_EQ(col.corrupted_guards() + out.corrupted_guards(), 0u);
  Tensor bad(ctx, {1, 3, 43, 56}, DType::F32, "bad");
  EXPECT_THROW(ops::patch_im2col(rec, bad, k, mean, sd, col), Error);
}

TEST(AssembleTokens, SpecialSetsThenPatchesWithPos) {
  Context& ctx = context();
  const int64_t F = 3, n_special = 5, patches = 7, C = 6, T = n_special + patches;
  const uint32_t seed = test_seed();
  // Source: frames of 9 rows where the patches start at row 2 (like DINO's output after cls + regs).
  const int64_t src_rows = 9;
  auto special = random_floats(2 * n_special * C, seed), src = random_floats(F * src_rows * C, seed + 1),
       pos = random_floats((1 + patches) * C, seed + 2);
  GuardedTensor sp(ctx, {2, n_special, C}, &special), s(ctx, {F, src_rows, C}, &src), po(ctx, {1 + patches, C}, &pos),
      out(ctx, {F, T, C});
  Recorder rec(ctx);
  const TensorView pv = po.view();
  ops::assemble_tokens(rec, sp, {s.view(), src_rows * C, 2 * C}, &pv, 1, out);
  rec.run();
  std::vector<float> want(F * T * C);
  for (int64_t f = 0; f < F; ++f)
    for (int64_t t = 0; t < T; ++t)
      for (int64_t c = 0; c < C; ++c)
        want[(f * T + t) * C + c] = t < n_special ? special[((f == 0 ? 0 : 1) * n_special + t) * C + c]
                                                  : src[f * src_rows * C + 2 * C + (t - n_special) * C + c] +
                                                        pos[(1 + t - n_special) * C + c];
  expect_close(out.to_host(), want, 0, 0, "assemble");
  EXPECT_EQ(out.corrupted_guards(), 0u);
}

TEST(CopyRows, WritesTheLeftAndRightHalvesOfAConcat) {
  Context& ctx = context();
  const int64_t rows = 17, C = 5;
  auto a = random_floats(rows * C, test_seed()), b = random_floats(rows * C, test_seed() + 1);
  GuardedTensor ta(ctx, {rows, C}, &a), tb(ctx, {rows, C}, &b), cat(ctx, {rows, 2 * C});
  Recorder rec(ctx);
  ops::copy_rows(rec, ta, 0, C, cat, 0, 2 * C, rows, C);
  ops::copy_rows(rec, tb, 0, C, cat, C, 2 * C, rows, C);
  rec.run();
  std::vector<float> want(rows * 2 * C);
  for (int64_t r = 0; r < rows; ++r)
    for (int64_t c = 0; c < C; ++c) {
      want[r * 2 * C + c] = a[r * C + c];
      want[r * 2 * C + C + c] = b[r * C + c];
    }
  expect_close(cat.to_host(), want, 0, 0, "concat");
  EXPECT_EQ(cat.corrupted_guards(), 0u);
  EXPECT_THROW(ops::copy_rows(rec, ta, 0, C, cat, C + 1, 2 * C, rows, C), Error);
}

TEST(Adaln, ModulateMatchesReference) {
  Context& ctx = context();
  const int64_t rows = 3, C = 129;
  auto x = random_floats(rows * C, test_seed(), -3, 3), m = random_floats(rows * 3 * C, test_seed() + 1);
  GuardedTensor tx(ctx, {rows, C}, &x), tm(ctx, {rows, 3 * C}, &m), ty(ctx, {rows, C});
  Recorder rec(ctx);
  ops::adaln_modulate(rec, tx, tm, 1e-6f, ty);
  rec.run();
  std::vector<float> want(rows * C);
  ref::adaln_modulate(x, m, rows, C, 1e-6f, want);
  expect_close(ty.to_host(), want, 1e-5, 1e-12, "adaln");
}

TEST(Silu, MatchesDefinition) {
  Context& ctx = context();
  auto x = random_floats(1001, test_seed(), -9, 9);
  GuardedTensor tx(ctx, {1001}, &x), ty(ctx, {1001});
  Recorder rec(ctx);
  ops::unary(rec, ops::Elementwise::Silu, tx, ty);
  rec.run();
  std::vector<float> want(1001);
  for (size_t i = 0; i < want.size(); ++i) want[i] = x[i] * ref::sigmoid(x[i]);
  expect_close(ty.to_host(), want, 5e-6, 1e-12, "silu");
}

}  // namespace
}  // namespace vge::test

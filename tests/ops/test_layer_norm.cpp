// LayerNorm (shaders/layer_norm.comp) vs the CPU reference on odd row counts and widths (a fixed
// list and seeded random shapes).
#include <gtest/gtest.h>

#include "ops/layer_norm.h"
#include "ops/ref/reference.h"
#include "row_cases.h"
#include "support/gpu_fixture.h"

namespace vge::test {
namespace {

class LayerNormT : public ::testing::TestWithParam<RowCase> {};

void check_layer_norm(int64_t rows, int64_t C, uint32_t seed) {
  Context& ctx = context();
  // An offset mean exercises the two-pass variance.
  auto xh = random_floats(rows * C, seed, 2.f, 6.f), wh = random_floats(C, seed + 1), bh = random_floats(C, seed + 2);
  GuardedTensor x(ctx, {rows, C}, &xh), w(ctx, {C}, &wh), b(ctx, {C}, &bh), y(ctx, {rows, C}), y2(ctx, {rows, C});
  Recorder rec(ctx);
  const TensorView wv = w.view(), bv = b.view();
  ops::layer_norm(rec, x, &wv, &bv, 1e-6f, y);
  ops::layer_norm(rec, x, nullptr, nullptr, 1e-5f, y2);
  rec.run();
  std::vector<float> want(rows * C);
  ref::layer_norm(xh, wh, bh, rows, C, 1e-6f, want);
  expect_close(y.to_host(), want, 2e-5, 1e-11, "affine eps=1e-6");
  ref::layer_norm(xh, {}, {}, rows, C, 1e-5f, want);
  expect_close(y2.to_host(), want, 2e-5, 1e-11, "plain eps=1e-5");
  EXPECT_EQ(y.corrupted_guards() + y2.corrupted_guards(), 0u);
}

TEST_P(LayerNormT, AffineAndPlainMatchReference) {
  const auto [rows, C] = GetParam();
  check_layer_norm(rows, C, test_seed());
}

TEST_P(LayerNormT, InPlace) {
  const auto [rows, C] = GetParam();
  Context& ctx = context();
  auto xh = random_floats(rows * C, test_seed());
  GuardedTensor x(ctx, {rows, C}, &xh);
  Recorder rec(ctx);
  ops::layer_norm(rec, x, nullptr, nullptr, 1e-5f, x);
  rec.run();
  std::vector<float> want(rows * C);
  ref::layer_norm(xh, {}, {}, rows, C, 1e-5f, want);
  expect_close(x.to_host(), want, 2e-5, 1e-11, "in place");
  EXPECT_EQ(x.corrupted_guards(), 0u) << "write outside the tensor";
}

TEST(LayerNormRandom, SeededOddShapes) { check_random_row_cases("LayerNorm", test_seed(), check_layer_norm); }

INSTANTIATE_TEST_SUITE_P(Shapes, LayerNormT, kRowCases, row_name);

}  // namespace
}  // namespace vge::test

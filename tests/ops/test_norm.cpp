// LayerNorm and row softmax vs the CPU reference on odd row counts and widths (a fixed list
// and seeded random shapes).
#include <gtest/gtest.h>

#include <random>

#include "ops/norm.h"
#include "ops/ref/reference.h"
#include "support/gpu_fixture.h"

namespace vge::test {
namespace {

struct RowCase {
  int64_t rows, C;
};
void PrintTo(const RowCase& c, std::ostream* os) { *os << c.rows << "x" << c.C; }
std::string row_name(const ::testing::TestParamInfo<RowCase>& p) {
  return "rows" + std::to_string(p.param.rows) + "_C" + std::to_string(p.param.C);
}
const auto kRowCases = ::testing::Values(RowCase{1, 1}, RowCase{1, 3}, RowCase{3, 7}, RowCase{33, 64},
                                         RowCase{257, 33}, RowCase{5, 1025}, RowCase{17, 1024});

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

void check_softmax(int64_t rows, int64_t C, uint32_t seed) {
  Context& ctx = context();
  // Large logits: without max-subtraction exp() would overflow.
  auto xh = random_floats(rows * C, seed, -60.f, 60.f);
  GuardedTensor x(ctx, {rows, C}, &xh), y(ctx, {rows, C});
  Recorder rec(ctx);
  ops::softmax(rec, x, 1.5f, y);
  rec.run();
  std::vector<float> want(rows * C);
  ref::softmax(xh, rows, C, 1.5f, want);
  const auto got = y.to_host();
  // Logits reach |90|: rounding x*scale to fp32 alone moves exp() by 90 * 2^-24 ~ 5e-6 relative.
  expect_close(got, want, 2e-5, 1e-10, "softmax");
  for (int64_t r = 0; r < rows; ++r) {
    double s = 0;
    for (int64_t c = 0; c < C; ++c) s += got[r * C + c];
    EXPECT_NEAR(s, 1.0, 1e-5) << "row " << r;
  }
  EXPECT_EQ(y.corrupted_guards(), 0u);
}

// Seeded random shapes next to the fixed lists: odd row counts and widths (the seed is logged
// by test_seed(), each shape by SCOPED_TRACE).
std::vector<RowCase> random_row_cases(uint32_t seed, int count) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int64_t> rows(0, 99), width(0, 699);
  std::vector<RowCase> out;
  for (int i = 0; i < count; ++i) out.push_back({2 * rows(rng) + 1, 2 * width(rng) + 1});
  return out;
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

TEST(LayerNormRandom, SeededOddShapes) {
  const uint32_t seed = test_seed();
  for (const auto& c : random_row_cases(seed, 4)) {
    SCOPED_TRACE("LayerNorm " + std::to_string(c.rows) + "x" + std::to_string(c.C) + " seed " + std::to_string(seed));
    check_layer_norm(c.rows, c.C, seed + uint32_t(c.rows * 7919 + c.C));
  }
}

INSTANTIATE_TEST_SUITE_P(Shapes, LayerNormT, kRowCases, row_name);

class SoftmaxT : public ::testing::TestWithParam<RowCase> {};

TEST_P(SoftmaxT, MatchesReference) {
  const auto [rows, C] = GetParam();
  check_softmax(rows, C, test_seed());
}

TEST(SoftmaxRandom, SeededOddShapes) {
  const uint32_t seed = test_seed();
  for (const auto& c : random_row_cases(seed, 4)) {
    SCOPED_TRACE("softmax " + std::to_string(c.rows) + "x" + std::to_string(c.C) + " seed " + std::to_string(seed));
    check_softmax(c.rows, c.C, seed + uint32_t(c.rows * 7919 + c.C));
  }
}

INSTANTIATE_TEST_SUITE_P(Shapes, SoftmaxT, kRowCases, row_name);

}  // namespace
}  // namespace vge::test

// Row softmax (shaders/softmax.comp) vs the CPU reference on odd row counts and widths (a fixed
// list and seeded random shapes).
#include <gtest/gtest.h>

#include "ops/ref/reference.h"
#include "ops/softmax.h"
#include "row_cases.h"
#include "support/gpu_fixture.h"

namespace vge::test {
namespace {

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

class SoftmaxT : public ::testing::TestWithParam<RowCase> {};

TEST_P(SoftmaxT, MatchesReference) {
  const auto [rows, C] = GetParam();
  check_softmax(rows, C, test_seed());
}

TEST(SoftmaxRandom, SeededOddShapes) { check_random_row_cases("softmax", test_seed(), check_softmax); }

INSTANTIATE_TEST_SUITE_P(Shapes, SoftmaxT, kRowCases, row_name);

}  // namespace
}  // namespace vge::test

// Strided copies (shaders/copy_rows.comp): the halves of a concat, and an out-of-bounds range.
#include <gtest/gtest.h>

#include "ops/copy_rows.h"
#include "support/gpu_fixture.h"

namespace vge::test {
namespace {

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

}  // namespace
}  // namespace vge::test

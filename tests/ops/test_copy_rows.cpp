// Strided copies (shaders/copy_rows.comp): the halves of a concat, and an out-of-bounds range.
#include <gtest/gtest.h>

#include "ops/copy_rows.h"
#include "support/gpu_fixture.h"

namespace vge::test {
namespace {

TEST(CopyRows, WritesTheLeftAndRightHalvesOfAConcat) {
  Context& ctx = context();
  // C = 5 copies floats, C = 12 vec4s (rows, strides and offsets all whole vec4s).
  for (const int64_t C : {5, 12}) {
  SCOPED_TRACE("C=" + std::to_string(C));
  const int64_t rows = 17;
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
}

TEST(CopyRows, ARangeThatStartsInsideAVec4IsCopiedAsFloats) {
  // cols and strides are whole vec4s, the first element is not: the float kernel, same result.
  Context& ctx = context();
  const int64_t rows = 9, C = 8, stride = 12;
  auto a = random_floats(rows * stride, test_seed());
  GuardedTensor ta(ctx, {rows, stride}, &a), out(ctx, {rows, stride});
  Recorder rec(ctx);
  ops::copy_rows(rec, ta, 1, stride, out, 3, stride, rows - 1, C);
  rec.run();
  const auto got = out.to_host();
  for (int64_t r = 0; r + 1 < rows; ++r)
    for (int64_t c = 0; c < C; ++c) ASSERT_EQ(got[3 + r * stride + c], a[1 + r * stride + c]) << r << "," << c;
  EXPECT_EQ(out.corrupted_guards(), 0u);
}

}  // namespace
}  // namespace vge::test

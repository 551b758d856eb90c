// The normalised patch-embed im2col (shaders/patch_im2col.comp), checked as a whole conv
// through the GEMM.
#include <gtest/gtest.h>

#include <array>

#include "ops/gemm.h"
#include "ops/patch_im2col.h"
#include "ops/ref/reference.h"
#include "support/gpu_fixture.h"

namespace vge::test {
namespace {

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

}  // namespace
}  // namespace vge::test

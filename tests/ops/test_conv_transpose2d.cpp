// ConvTranspose2d with kernel = stride = 4 and 2 on NHWC (the GEMM + shaders/conv_transpose2d.comp)
// vs an NCHW CPU reference, also past one binding.
#include <gtest/gtest.h>

#include "ops/conv_transpose2d.h"
#include "ops/ref/reference.h"
#include "support/gpu_fixture.h"

namespace vge::test {
namespace {

TEST(ConvTranspose2d, KernelEqualsStride) {
  Context& ctx = context();
  // OC = 7 scatters floats, OC = 12 vec4s.
  for (const int64_t OC : {7, 12})
  for (int64_t k : {4, 2}) {
    const int64_t F = 2, C = 5, H = 3, W = 4;
    auto x = random_floats(F * C * H * W, test_seed() + uint32_t(k)), w = random_floats(C * OC * k * k, test_seed() + 9),
         b = random_floats(OC, test_seed() + 10);
    auto xh = ref::nchw_to_nhwc(x, F, C, H, W);
    auto wg = ops::conv_transpose_weight_to_gemm(w, C, OC, k);
    auto bg = ops::tile_bias(b, k * k);
    GuardedTensor tx(ctx, {F, H, W, C}, &xh), tw(ctx, {k * k * OC, C}, &wg), tb(ctx, {k * k * OC}, &bg),
        ty(ctx, {F, H * k, W * k, OC});
    Recorder rec(ctx);
    const TensorView bv = tb.view();
    ops::conv_transpose2d(rec, tx, tw, &bv, k, ty);
    rec.run();
    auto want = ref::conv_transpose2d_nchw(x, F, C, H, W, w, b, OC, k);
    expect_close(ref::nhwc_to_nchw(ty.to_host(), F, H * k, W * k, OC), want, 1e-5, 1e-12,
                 "k=" + std::to_string(k) + " OC=" + std::to_string(OC));
    EXPECT_EQ(ty.corrupted_guards(), 0u);
  }
}

TEST(ConvTranspose2d, OutputBeyondOneBindingGoesInFrameChunks) {
  // More output floats than one storage binding holds: the op splits frames (VGGT-1B's 4× layer
  // at 8 frames is 130 MiB). Chunks must land on the right frames.
  Context& ctx = context();
  const uint64_t range = ctx.caps().max_storage_buffer_range;
  if (range >= (1ull << 30)) GTEST_SKIP() << "device allows bindings of " << range << " bytes";
  const int64_t k = 4, C = 3, H = 32, W = 33, OC = 64;
  const int64_t frame_floats = H * W * k * k * OC, F = int64_t(range / 4) / frame_floats + 2;
  auto x = random_floats(F * C * H * W, test_seed()), w = random_floats(C * OC * k * k, test_seed() + 1),
       b = random_floats(OC, test_seed() + 2);
  auto xh = ref::nchw_to_nhwc(x, F, C, H, W);
  auto wg = ops::conv_transpose_weight_to_gemm(w, C, OC, k);
  auto bg = ops::tile_bias(b, k * k);
  Tensor tx = Tensor::from_host(ctx, {F, H, W, C}, xh.data(), "x"), tw = Tensor::from_host(ctx, {k * k * OC, C}, wg.data(), "w"),
         tb = Tensor::from_host(ctx, {k * k * OC}, bg.data(), "b"), ty(ctx, {F, H * k, W * k, OC}, DType::F32, "y");
  Recorder rec(ctx);
  const TensorView bv = tb.view();
  ops::conv_transpose2d(rec, tx, tw, &bv, k, ty);
  rec.run();
  auto want = ref::conv_transpose2d_nchw(x, F, C, H, W, w, b, OC, k);
  expect_close(ref::nhwc_to_nchw(ty.to_host(ctx), F, H * k, W * k, OC), want, 1e-5, 1e-12, "frame chunks");
}

}  // namespace
}  // namespace vge::test

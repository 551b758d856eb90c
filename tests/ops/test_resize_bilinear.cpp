// Bilinear resizes with align_corners=True on NHWC (shaders/resize_bilinear.comp) vs an NCHW CPU
// reference, up and down, also past one binding.
#include <gtest/gtest.h>

#include "ops/ref/reference.h"
#include "ops/resize_bilinear.h"
#include "support/gpu_fixture.h"

namespace vge::test {
namespace {

TEST(ResizeBilinear, AlignCornersUpAndDown) {
  Context& ctx = context();
  struct R {
    int64_t ih, iw, oh, ow;
  };
  // C = 3 runs the float kernel, C = 8 the vec4 one.
  for (const int64_t C : {3, 8})
  for (R r : {R{3, 4, 6, 8}, R{3, 4, 24, 32}, R{24, 32, 42, 56}, R{5, 7, 3, 2}, R{1, 1, 4, 3}, R{4, 5, 1, 1}}) {
    const int64_t F = 2;
    auto x = random_floats(F * C * r.ih * r.iw, test_seed());
    auto xh = ref::nchw_to_nhwc(x, F, C, r.ih, r.iw);
    GuardedTensor tx(ctx, {F, r.ih, r.iw, C}, &xh), ty(ctx, {F, r.oh, r.ow, C});
    Recorder rec(ctx);
    ops::resize_bilinear(rec, tx, ty);
    rec.run();
    auto want = ref::resize_bilinear_nchw(x, F, C, r.ih, r.iw, r.oh, r.ow);
    // The kernel computes source coordinates in fp32 as torch does (scale * index):
    // ~6e-8 relative on coordinates up to 55 moves values by a few 1e-6.
    expect_close(ref::nhwc_to_nchw(ty.to_host(), F, r.oh, r.ow, C), want, 5e-6, 1e-12,
                 std::to_string(r.ih) + "x" + std::to_string(r.iw) + "->" + std::to_string(r.oh) + "x" +
                     std::to_string(r.ow) + " C=" + std::to_string(C));
    EXPECT_EQ(ty.corrupted_guards(), 0u);
  }
}

TEST(ResizeBilinear, OutputBeyondOneBindingGoesInChunksOfWholePixels) {
  // A DPT full-resolution feature map is larger than one storage binding: the op writes it
  // in chunks of whole pixels (C = 17 does not divide the 64-element alignment; C = 20, the vec4
  // kernel, neither).
  Context& ctx = context();
  const uint64_t range = ctx.caps().max_storage_buffer_range;
  if (range >= (1ull << 30)) GTEST_SKIP() << "device allows bindings of " << range << " bytes";
  for (const int64_t C : {17, 20}) {
  const int64_t F = 1, IH = 9, IW = 13;
  const int64_t OW = 1400, OH = int64_t(range / 4) / (OW * C) + 3;
  auto x = random_floats(F * C * IH * IW, test_seed());
  auto xh = ref::nchw_to_nhwc(x, F, C, IH, IW);
  Tensor tx = Tensor::from_host(ctx, {F, IH, IW, C}, xh.data(), "x"), ty(ctx, {F, OH, OW, C}, DType::F32, "y");
  Recorder rec(ctx);
  ops::resize_bilinear(rec, tx, ty);
  rec.run();
  auto want = ref::resize_bilinear_nchw(x, F, C, IH, IW, OH, OW);
  expect_close(ref::nhwc_to_nchw(ty.to_host(ctx), F, OH, OW, C), want, 5e-6, 1e-12, "chunks C=" + std::to_string(C));
  }
}

}  // namespace
}  // namespace vge::test

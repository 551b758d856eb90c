// DPT convolutions and resampling on NHWC vs NCHW CPU references (PyTorch's
// layouts): 3×3 stride 1/2 with padding, 1×1, fused ReLU, ConvTranspose2d with
// kernel = stride = 4 and 2, and bilinear resizes with align_corners=True.
#include <gtest/gtest.h>

#include "ops/conv.h"
#include "ops/ref/reference.h"
#include "support/gpu_fixture.h"

namespace vge::test {
namespace {

struct ConvCase {
  int64_t F, C, H, W, OC, k, stride, pad;
  bool bias, relu;
};
void PrintTo(const ConvCase& c, std::ostream* os) {
  *os << c.F << "x" << c.C << "x" << c.H << "x" << c.W << " -> " << c.OC << " k" << c.k << " s" << c.stride << " p" << c.pad;
}
std::string conv_name(const ::testing::TestParamInfo<ConvCase>& p) {
  const auto& c = p.param;
  return "F" + std::to_string(c.F) + "_C" + std::to_string(c.C) + "_" + std::to_string(c.H) + "x" + std::to_string(c.W) +
         "_OC" + std::to_string(c.OC) + "_k" + std::to_string(c.k) + "s" + std::to_string(c.stride) + "p" +
         std::to_string(c.pad) + (c.bias ? "_bias" : "") + (c.relu ? "_relu" : "");
}

class Conv2dT : public ::testing::TestWithParam<ConvCase> {};

TEST_P(Conv2dT, MatchesNchwReference) {
  const auto c = GetParam();
  const uint32_t seed = test_seed();
  Context& ctx = context();
  auto x = random_floats(c.F * c.C * c.H * c.W, seed), w = random_floats(c.OC * c.C * c.k * c.k, seed + 1),
       b = random_floats(c.OC, seed + 2);
  const int64_t OH = (c.H + 2 * c.pad - c.k) / c.stride + 1, OW = (c.W + 2 * c.pad - c.k) / c.stride + 1;
  auto xh = ref::nchw_to_nhwc(x, c.F, c.C, c.H, c.W);
  auto wg = ops::conv_weight_to_gemm(w, c.OC, c.C, c.k, c.k);
  GuardedTensor tx(ctx, {c.F, c.H, c.W, c.C}, &xh), tw(ctx, {c.OC, c.k * c.k * c.C}, &wg), tb(ctx, {c.OC}, &b),
      ty(ctx, {c.F, OH, OW, c.OC});
  Recorder rec(ctx);
  const TensorView bv = tb.view();
  ops::conv2d(rec, tx, tw, c.bias ? &bv : nullptr, {c.k, c.k, c.stride, c.pad}, ty,
              c.relu ? ops::Activation::Relu : ops::Activation::None);
  rec.run();
  auto want = ref::conv2d_nchw(x, c.F, c.C, c.H, c.W, w, c.bias ? std::span<const float>(b) : std::span<const float>(),
                               c.OC, c.k, c.k, c.stride, c.pad);
  if (c.relu)
    for (auto& v : want) v = std::max(v, 0.f);
  expect_close(ref::nhwc_to_nchw(ty.to_host(), c.F, OH, OW, c.OC), want, 2e-6 * c.C * c.k * c.k, 1e-11, conv_name({c, 0}));
  EXPECT_EQ(ty.corrupted_guards(), 0u);
}

INSTANTIATE_TEST_SUITE_P(Shapes, Conv2dT,
                         ::testing::Values(ConvCase{2, 3, 7, 9, 5, 3, 1, 1, true, false},
                                           ConvCase{1, 16, 6, 8, 16, 3, 1, 1, false, false},
                                           ConvCase{3, 8, 5, 7, 4, 3, 2, 1, true, false},  // resize_layers.3
                                           ConvCase{1, 33, 3, 4, 17, 3, 2, 1, true, true},
                                           ConvCase{2, 7, 5, 3, 9, 1, 1, 0, true, false},  // 1×1 → GEMM
                                           ConvCase{1, 4, 1, 1, 3, 3, 1, 1, true, true}),
                         conv_name);

TEST(ConvTranspose2d, KernelEqualsStride) {
  Context& ctx = context();
  for (int64_t k : {4, 2}) {
    const int64_t F = 2, C = 5, H = 3, W = 4, OC = 7;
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
    expect_close(ref::nhwc_to_nchw(ty.to_host(), F, H * k, W * k, OC), want, 1e-5, 1e-12, "k=" + std::to_string(k));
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

TEST(ResizeBilinear, AlignCornersUpAndDown) {
  Context& ctx = context();
  struct R {
    int64_t ih, iw, oh, ow;
  };
  for (R r : {R{3, 4, 6, 8}, R{3, 4, 24, 32}, R{24, 32, 42, 56}, R{5, 7, 3, 2}, R{1, 1, 4, 3}, R{4, 5, 1, 1}}) {
    const int64_t F = 2, C = 3;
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
                 std::to_string(r.ih) + "x" + std::to_string(r.iw) + "->" + std::to_string(r.oh) + "x" + std::to_string(r.ow));
    EXPECT_EQ(ty.corrupted_guards(), 0u);
  }
}

TEST(ResizeBilinear, OutputBeyondOneBindingGoesInChunksOfWholePixels) {
  // A DPT full-resolution feature map is larger than one storage binding: the op writes it
  // in chunks of whole pixels (C = 17 does not divide the 64-element alignment).
  Context& ctx = context();
  const uint64_t range = ctx.caps().max_storage_buffer_range;
  if (range >= (1ull << 30)) GTEST_SKIP() << "device allows bindings of " << range << " bytes";
  const int64_t F = 1, C = 17, IH = 9, IW = 13;
  const int64_t OW = 1400, OH = int64_t(range / 4) / (OW * C) + 3;
  auto x = random_floats(F * C * IH * IW, test_seed());
  auto xh = ref::nchw_to_nhwc(x, F, C, IH, IW);
  Tensor tx = Tensor::from_host(ctx, {F, IH, IW, C}, xh.data(), "x"), ty(ctx, {F, OH, OW, C}, DType::F32, "y");
  Recorder rec(ctx);
  ops::resize_bilinear(rec, tx, ty);
  rec.run();
  auto want = ref::resize_bilinear_nchw(x, F, C, IH, IW, OH, OW);
  expect_close(ref::nhwc_to_nchw(ty.to_host(ctx), F, OH, OW, C), want, 5e-6, 1e-12, "chunks");
}

}  // namespace
}  // namespace vge::test

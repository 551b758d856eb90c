// DPT Conv2d on NHWC (shaders/conv2d.comp + the GEMM) vs an NCHW CPU reference (PyTorch's
// layout): 3×3 stride 1/2 with padding, 1×1, fused ReLU.
#include <gtest/gtest.h>

#include "ops/conv2d.h"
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

}  // namespace
}  // namespace vge::test

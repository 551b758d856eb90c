// The tracker's CorrBlock pyramid (shaders/avg_pool2x2_nhwc.comp) vs avg_pool2d 2×2 on odd sizes.
#include <gtest/gtest.h>

#include "ops/avg_pool2x2_nhwc.h"
#include "ops/ref/reference.h"
#include "support/gpu_fixture.h"

namespace vge::test {
namespace {

TEST(AvgPool2x2Nhwc, OddSizesFloor) {
  Context& ctx = context();
  struct Case {
    int64_t F, H, W, C;
  };
  // The last: 5 frames of a 518² track feature map at stride 2 (259², 128 channels), 164 MiB in all:
  // split by frames across bindings (an odd size, so no frame starts aligned).
  for (Case c : {Case{3, 21, 28, 16}, Case{2, 5, 7, 3}, Case{1, 2, 3, 5}, Case{2, 9, 4, 33}, Case{5, 259, 259, 128}}) {
    auto x = random_floats(size_t(c.F * c.C * c.H * c.W), test_seed() + uint32_t(c.H));
    auto xh = ref::nchw_to_nhwc(x, c.F, c.C, c.H, c.W);
    GuardedTensor tx(ctx, {c.F, c.H, c.W, c.C}, &xh), ty(ctx, {c.F, c.H / 2, c.W / 2, c.C});
    Recorder rec(ctx);
    ops::avg_pool2x2_nhwc(rec, tx, ty);
    rec.run();
    const auto want = ref::avg_pool2x2_nchw(x, c.F, c.C, c.H, c.W);
    expect_close(ref::nhwc_to_nchw(ty.to_host(), c.F, c.H / 2, c.W / 2, c.C), want, 1e-6, 1e-12,
                 std::to_string(c.H) + "x" + std::to_string(c.W));
    EXPECT_EQ(ty.corrupted_guards(), 0u);
  }
}

}  // namespace
}  // namespace vge::test

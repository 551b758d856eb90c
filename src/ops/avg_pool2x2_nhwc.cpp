#include "ops/avg_pool2x2_nhwc.h"

#include "ops/common.h"

namespace vge::ops {

namespace {
constexpr uint32_t kLocal = 64;
}  // namespace

void avg_pool2x2_nhwc(Recorder& rec, const TensorView& x, const TensorView& y) {
  require_nhwc(x, "avg_pool2x2_nhwc", "x");
  require_nhwc(y, "avg_pool2x2_nhwc", "y");
  const int64_t F = x.shape[0], H = x.shape[1], W = x.shape[2], C = x.shape[3];
  const Shape want{F, H / 2, W / 2, C};
  require(y.shape == want, "avg_pool2x2_nhwc", "y must be " + shape_string(want) + ", got " + shape_string(y.shape));
  if (y.numel() == 0) return;
  require_u32(x.numel(), "avg_pool2x2_nhwc");
  Context& ctx = rec.ctx();
  AvgPoolPush p{uint32_t(F), uint32_t(H), uint32_t(W), uint32_t(C)};
  rec.dispatch(storage_kernel(ctx, "avg_pool2x2_nhwc", 2, sizeof p, kLocal), {x.span, y.span}, p,
               {grid_groups(ctx, y.numel(), kLocal)},
               {"avg_pool2x2", shape_string(x.shape), 4.0 * y.numel(), 4.0 * (x.numel() + y.numel())});
}

}  // namespace vge::ops

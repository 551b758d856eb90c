#include "ops/avg_pool2x2_nhwc.h"

#include "ops/common.h"
#include "ops/row_chunks.h"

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
  Context& ctx = rec.ctx();
  const Kernel& k = storage_kernel(ctx, "avg_pool2x2_nhwc", 2, sizeof(AvgPoolPush), kLocal);
  for (const RowChunk& c : row_chunks(ctx, "avg_pool2x2_nhwc", F,
                                      {rows_of("x", x.reshaped({F, H * W * C})),
                                       rows_of("y", y.reshaped({F, (H / 2) * (W / 2) * C}))})) {
    AvgPoolPush p{uint32_t(c.rows), uint32_t(H), uint32_t(W), uint32_t(C), uint32_t(c[0].first), uint32_t(c[1].first)};
    const double n = double(c.rows) * (H / 2) * (W / 2) * C;
    rec.dispatch(k, {c[0].span, c[1].span}, p, {grid_groups(ctx, uint64_t(n), kLocal)},
                 {"avg_pool2x2", shape_string(x.shape), 4.0 * n, 4.0 * 5 * n});
  }
}

}  // namespace vge::ops

#include "ops/softmax.h"

#include "ops/common.h"
#include "ops/row_chunks.h"

namespace vge::ops {

void softmax(Recorder& rec, const TensorView& x, float scale, const TensorView& y) {
  require_f32(x, "softmax", "x");
  require_f32(y, "softmax", "y");
  require(!x.shape.empty() && x.shape == y.shape, "softmax",
          "x " + shape_string(x.shape) + " and y " + shape_string(y.shape) + " must match");
  const int64_t C = x.shape.back(), rows = leading_rows(x);
  if (rows == 0 || C == 0) return;
  Context& ctx = rec.ctx();
  const uint32_t S = subgroup_width(ctx);
  const Kernel& k = ctx.kernel({"softmax", {BindingKind::Storage, BindingKind::Storage},
                                sizeof(SoftmaxPush), {S}, S});
  const TensorView x2 = x.reshaped({rows, C}), y2 = y.reshaped({rows, C});
  for (const RowChunk& c : row_chunks(ctx, "softmax", rows, {rows_of("x", x2), rows_of("y", y2)})) {
    SoftmaxPush push{uint32_t(c.rows), uint32_t(C), scale, uint32_t(c[0].first), uint32_t(c[1].first)};
    rec.dispatch(k, {c[0].span, c[1].span}, push, {grid_groups(ctx, c.rows, 1)},
                 {"softmax", shape_string({c.rows, C}), 5.0 * c.rows * C, 8.0 * c.rows * C});
  }
}

}  // namespace vge::ops

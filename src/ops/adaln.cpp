#include "ops/adaln.h"

#include "ops/common.h"

namespace vge::ops {

void adaln_modulate(Recorder& rec, const TensorView& x, const TensorView& mod, float eps, const TensorView& y) {
  require_f32(x, "adaln_modulate", "x");
  require(!x.shape.empty() && x.shape == y.shape, "adaln_modulate", "x and y must match");
  const int64_t C = x.shape.back(), rows = leading_rows(x);
  require(mod.numel() == rows * 3 * C, "adaln_modulate",
          "mod must be [" + std::to_string(rows) + ", " + std::to_string(3 * C) + "], got " + shape_string(mod.shape));
  if (rows == 0) return;
  Context& ctx = rec.ctx();
  const uint32_t S = subgroup_width(ctx);
  const Kernel& k = ctx.kernel({"adaln_modulate", std::vector<BindingKind>(3, BindingKind::Storage), sizeof(AdalnPush), {S}, S});
  AdalnPush p{uint32_t(rows), uint32_t(C), eps};
  rec.dispatch(k, {x.span, mod.span, y.span}, p, {grid_groups(ctx, rows, 1)},
               {"adaln_modulate", shape_string(x.shape), 12.0 * rows * C, 24.0 * rows * C});
}

}  // namespace vge::ops

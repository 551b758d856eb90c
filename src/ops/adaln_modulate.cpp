#include "ops/adaln_modulate.h"

#include "ops/common.h"
#include "ops/row_chunks.h"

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
  const TensorView x2 = x.reshaped({rows, C}), m2 = mod.reshaped({rows, 3 * C}), y2 = y.reshaped({rows, C});
  for (const RowChunk& c : row_chunks(ctx, "adaln_modulate", rows, {rows_of("x", x2), rows_of("mod", m2), rows_of("y", y2)})) {
    AdalnPush p{uint32_t(c.rows), uint32_t(C), eps, uint32_t(c[0].first), uint32_t(c[1].first), uint32_t(c[2].first)};
    rec.dispatch(k, {c[0].span, c[1].span, c[2].span}, p, {grid_groups(ctx, c.rows, 1)},
                 {"adaln_modulate", shape_string(x.shape), 12.0 * c.rows * C, 24.0 * c.rows * C});
  }
}

}  // namespace vge::ops

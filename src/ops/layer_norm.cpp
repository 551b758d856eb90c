#include "ops/layer_norm.h"

#include "ops/common.h"
#include "ops/row_chunks.h"

namespace vge::ops {

void layer_norm(Recorder& rec, const TensorView& x, const TensorView* weight, const TensorView* bias,
                float eps, const TensorView& y) {
  require_f32(x, "layer_norm", "x");
  require_f32(y, "layer_norm", "y");
  require(!x.shape.empty() && x.shape == y.shape, "layer_norm",
          "x " + shape_string(x.shape) + " and y " + shape_string(y.shape) + " must match");
  const int64_t C = x.shape.back(), rows = leading_rows(x);
  require((weight == nullptr) == (bias == nullptr), "layer_norm", "weight and bias go together");
  if (weight) {
    require(weight->numel() == C && bias->numel() == C, "layer_norm",
            "weight/bias must have " + std::to_string(C) + " elements");
    require_f32(*weight, "layer_norm", "weight");
    require_f32(*bias, "layer_norm", "bias");
  }
  if (rows == 0 || C == 0) return;
  Context& ctx = rec.ctx();
  const uint32_t S = subgroup_width(ctx);
  const Kernel& k = ctx.kernel({"layer_norm",
                                {BindingKind::Storage, BindingKind::Storage, BindingKind::Storage, BindingKind::Storage},
                                sizeof(LayerNormPush), {S}, S});
  const TensorView x2 = x.reshaped({rows, C}), y2 = y.reshaped({rows, C});
  const TensorView none{x.span, {1}, DType::F32};
  for (const RowChunk& c : row_chunks(ctx, "layer_norm", rows,
                                      {rows_of("x", x2), rows_of("y", y2), whole("weight", weight ? *weight : none),
                                       whole("bias", bias ? *bias : none)})) {
    LayerNormPush push{uint32_t(c.rows), uint32_t(C), eps, weight ? 1u : 0u, uint32_t(c[0].first), uint32_t(c[1].first)};
    rec.dispatch(k, {c[0].span, c[2].span, c[3].span, c[1].span}, push, {grid_groups(ctx, c.rows, 1)},
                 {"layer_norm", shape_string({c.rows, C}), 8.0 * c.rows * C, 12.0 * c.rows * C});
  }
}

}  // namespace vge::ops

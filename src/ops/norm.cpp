#include "ops/norm.h"

#include "ops/common.h"

namespace vge::ops {

namespace {

// Rows per dispatch so that no binding exceeds maxStorageBufferRange.
int64_t rows_per_chunk(const Context& ctx, int64_t C) {
  int64_t rows = std::max<int64_t>(1, int64_t(ctx.caps().max_storage_buffer_range / 4) / std::max<int64_t>(C, 1));
  // Multiples of 64 rows keep chunk offsets aligned (64 * 4 bytes = 256 >= any minStorageBufferOffsetAlignment).
  return rows >= 64 ? rows - rows % 64 : rows;
}

}  // namespace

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
  const Kernel& k = ctx.kernel({"layernorm",
                                {BindingKind::Storage, BindingKind::Storage, BindingKind::Storage, BindingKind::Storage},
                                sizeof(LayerNormPush), {S}, S});
  const TensorView x2 = x.reshaped({rows, C}), y2 = y.reshaped({rows, C});
  const int64_t chunk = rows_per_chunk(ctx, C);
  for (int64_t r0 = 0; r0 < rows; r0 += chunk) {
    const int64_t n = std::min(chunk, rows - r0);
    LayerNormPush push{uint32_t(n), uint32_t(C), eps, weight ? 1u : 0u};
    const TensorView xs = x2.rows(r0, n), ys = y2.rows(r0, n);
    rec.dispatch(k, {xs.span, weight ? weight->span : xs.span, bias ? bias->span : xs.span, ys.span},
                 push, {grid_groups(ctx, n, 1)},
                 {"layer_norm", shape_string({n, C}), 8.0 * n * C, 12.0 * n * C});
  }
}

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
  const int64_t chunk = rows_per_chunk(ctx, C);
  for (int64_t r0 = 0; r0 < rows; r0 += chunk) {
    const int64_t n = std::min(chunk, rows - r0);
    SoftmaxPush push{uint32_t(n), uint32_t(C), scale};
    rec.dispatch(k, {x2.rows(r0, n).span, y2.rows(r0, n).span}, push, {grid_groups(ctx, n, 1)},
                 {"softmax", shape_string({n, C}), 5.0 * n * C, 8.0 * n * C});
  }
}

}  // namespace vge::ops

#include "ops/layer_norm.h"

#include "ops/common.h"
#include "ops/operand_reads.h"
#include "ops/row_chunks.h"

#include <algorithm>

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
  // C % 4 == 0 (every LayerNorm of the model) runs on vec4s (see the shader) where x and y start on a
  // vec4 (then so does every chunk's first row) and weight and bias can be whole texel views.
  const uint64_t texel_align = std::max<uint64_t>(ctx.caps().min_texel_buffer_offset_alignment, 16);
  const bool storage_reads = texel_views_smaller_than_storage(ctx);
  const bool params_aligned = !weight || storage_reads ||
                              (weight->span.offset % texel_align == 0 && bias->span.offset % texel_align == 0);
  const bool on_vec4s = x.span.offset % 16 == 0 && y.span.offset % 16 == 0 && params_aligned;
  const bool vec4 = C % 4 == 0 && on_vec4s;
  const VkFormat texel = vec4 && !storage_reads ? VK_FORMAT_R32G32B32A32_SFLOAT : VK_FORMAT_UNDEFINED;
  const BindingKind read = vec4 ? read_binding(storage_reads) : BindingKind::Storage;
  const Kernel& k = ctx.kernel({vec4 ? std::string("layer_norm_v4") + reads_suffix(storage_reads) : std::string("layer_norm"),
                                {read, read, read, BindingKind::Storage}, sizeof(LayerNormPush), {S}, S});
  const uint32_t q = vec4 ? 4 : 1;  // push constants count vec4s
  const TensorView x2 = x.reshaped({rows, C}), y2 = y.reshaped({rows, C});
  const TensorView none{x.span, {1}, DType::F32};
  for (const RowChunk& c : row_chunks(ctx, "layer_norm", rows,
                                      {rows_of("x", x2, texel), rows_of("y", y2), whole("weight", weight ? *weight : none, texel),
                                       whole("bias", bias ? *bias : none, texel)})) {
    auto bind = [&](int i) { return Binding(c[i].span, texel); };
    LayerNormPush push{uint32_t(c.rows), uint32_t(C / q), eps, weight ? 1u : 0u, uint32_t(c[0].first / q),
                       uint32_t(c[1].first / q)};
    // Without weight and bias, x is bound where they would be (aligned; the shader never reads them).
    rec.dispatch(k, {bind(0), weight ? bind(2) : bind(0), weight ? bind(3) : bind(0), c[1].span}, push,
                 {grid_groups(ctx, c.rows, 1)}, {"layer_norm", shape_string({c.rows, C}), 8.0 * c.rows * C, 12.0 * c.rows * C});
  }
}

}  // namespace vge::ops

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
  // C % 4 == 0 (every LayerNorm of the model) runs on vec4s (see the shader), weight and bias read
  // as texels where their offsets allow.
  const uint64_t texel_align = std::max<uint64_t>(ctx.caps().min_texel_buffer_offset_alignment, 16);
  const bool storage_reads = texel_views_smaller_than_storage(ctx);
  const bool params_aligned = !weight || storage_reads ||
                              (weight->span.offset % texel_align == 0 && bias->span.offset % texel_align == 0);
  const bool vec4 = C % 4 == 0 && params_aligned;
  const VkFormat texel = vec4 && !storage_reads ? VK_FORMAT_R32G32B32A32_SFLOAT : VK_FORMAT_UNDEFINED;
  const std::vector<uint32_t> spec{S};
  const Kernel& scalar = ctx.kernel({"layer_norm",
                                     {BindingKind::Storage, BindingKind::Storage, BindingKind::Storage, BindingKind::Storage},
                                     sizeof(LayerNormPush), spec, S});
  const BindingKind read = read_binding(storage_reads);
  const TensorView x2 = x.reshaped({rows, C}), y2 = y.reshaped({rows, C});
  const TensorView none{x.span, {1}, DType::F32};
  for (const RowChunk& c : row_chunks(ctx, "layer_norm", rows,
                                      {rows_of("x", x2, texel), rows_of("y", y2), whole("weight", weight ? *weight : none, texel),
                                       whole("bias", bias ? *bias : none, texel)})) {
    const bool v4 = vec4 && c[0].first % 4 == 0 && c[1].first % 4 == 0;
    const uint32_t q = v4 ? 4 : 1;
    const Kernel& k = v4 ? ctx.kernel({std::string("layer_norm_v4") + reads_suffix(storage_reads),
                                       {read, read, read, BindingKind::Storage}, sizeof(LayerNormPush), spec, S})
                         : scalar;
    auto bind = [&](int i) { return v4 ? Binding(c[i].span, texel) : Binding(c[i].span); };
    LayerNormPush push{uint32_t(c.rows), uint32_t(C / q), eps, weight ? 1u : 0u, uint32_t(c[0].first / q),
                       uint32_t(c[1].first / q)};
    // Without weight and bias, x is bound where they would be (aligned; the shader never reads them).
    rec.dispatch(k, {bind(0), weight ? bind(2) : bind(0), weight ? bind(3) : bind(0), c[1].span}, push,
                 {grid_groups(ctx, c.rows, 1)}, {"layer_norm", shape_string({c.rows, C}), 8.0 * c.rows * C, 12.0 * c.rows * C});
  }
}

}  // namespace vge::ops

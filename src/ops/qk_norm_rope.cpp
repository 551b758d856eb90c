#include "ops/qk_norm_rope.h"

#include <cmath>

#include "ops/common.h"
#include "ops/row_chunks.h"

namespace vge::ops {

std::vector<float> rope_table(int64_t head_dim, int64_t max_pos, float base) {
  const int64_t dim = head_dim / 2;  // one of the two halves (y or x)
  std::vector<float> inv_freq(dim / 2);
  for (int64_t j = 0; j < dim / 2; ++j) {
    const float exponent = float(2 * j) / float(dim);  // torch.arange(0, dim, 2).float() / dim
    inv_freq[j] = 1.0f / std::pow(base, exponent);
  }
  std::vector<float> table(2 * max_pos * dim);
  for (int64_t p = 0; p < max_pos; ++p)
    for (int64_t j = 0; j < dim; ++j) {
      const float angle = float(p) * inv_freq[j % (dim / 2)];  // fp32, as einsum in fp32
      table[p * dim + j] = std::cos(angle);
      table[max_pos * dim + p * dim + j] = std::sin(angle);
    }
  return table;
}

void qk_norm_rope(Recorder& rec, const TensorView& qkv, int64_t heads, const TensorView* q_norm,
                  const TensorView* k_norm, float eps, const TensorView* rope, int64_t max_pos, const TokenGrid& grid) {
  require_f32(qkv, "qk_norm_rope", "qkv");
  require(!qkv.shape.empty() && qkv.shape.back() % (3 * heads) == 0, "qk_norm_rope",
          "qkv " + shape_string(qkv.shape) + " is not [.., 3*heads*d]");
  const int64_t d = qkv.shape.back() / (3 * heads), tokens = leading_rows(qkv);
  require(d <= 256, "qk_norm_rope", "head_dim must be at most 256, got " + std::to_string(d));
  require(!rope || d % 4 == 0, "qk_norm_rope",
          "2D RoPE rotates halves of each half of a head: head_dim must be a multiple of 4, got " + std::to_string(d));
  require((q_norm == nullptr) == (k_norm == nullptr), "qk_norm_rope", "q_norm and k_norm go together");
  if (q_norm) require(q_norm->numel() == 2 * d && k_norm->numel() == 2 * d, "qk_norm_rope", "norm params must be [2*d]");
  if (rope) {
    require(rope->numel() == 2 * max_pos * (d / 2), "qk_norm_rope", "RoPE table size mismatch");
    require(grid.tokens_per_frame > 0 && tokens % grid.tokens_per_frame == 0, "qk_norm_rope",
            "tokens are not whole frames");
    const int64_t patches = grid.tokens_per_frame - grid.patch_start;
    require(patches % grid.grid_w == 0 && patches / grid.grid_w + 1 <= max_pos && grid.grid_w + 1 <= max_pos,
            "qk_norm_rope", "RoPE table too short for the patch grid");
  }
  if (!q_norm && !rope) return;
  if (tokens == 0) return;
  Context& ctx = rec.ctx();
  const uint32_t local = 64;
  // head_dim % 16 == 0 (VGGT's 64): the vec4 kernel, where the chunk starts on a vec4.
  const bool whole_vec4s = d % 16 == 0;
  auto kernel = [&](bool vec4) -> const Kernel& {
    return ctx.kernel({vec4 ? "qk_norm_rope_v4" : "qk_norm_rope", std::vector<BindingKind>(4, BindingKind::Storage),
                       sizeof(QkNormRopePush), {local}});
  };
  const BufferSpan dummy = qkv.span;
  const TensorView none{dummy, {1}, DType::F32};
  const TensorView qkv2 = qkv.reshaped({tokens, 3 * heads * d});
  const int64_t max_groups = ctx.caps().max_workgroup_count[0];  // one invocation per token, head and q|k
  for (const RowChunk& c : row_chunks(ctx, "qk_norm_rope", tokens,
                                      {rows_of("qkv", qkv2), whole("q_norm", q_norm ? *q_norm : none),
                                       whole("k_norm", k_norm ? *k_norm : none), whole("rope", rope ? *rope : none)},
                                      1, max_groups * local / (2 * heads))) {
    const bool vec4 = whole_vec4s && c[0].first % 4 == 0;
    QkNormRopePush p{uint32_t(c.rows), uint32_t(rope ? grid.tokens_per_frame : 1), uint32_t(grid.patch_start),
                     uint32_t(std::max<int64_t>(grid.grid_w, 1)), uint32_t(heads), uint32_t(d), uint32_t(max_pos), eps,
                     (q_norm ? 1u : 0u) | (rope ? 2u : 0u), uint32_t(c[0].first / (vec4 ? 4 : 1)), uint32_t(c.first_row)};
    const int64_t items = c.rows * heads * 2;
    rec.dispatch(kernel(vec4), {c[0].span, c[1].span, c[2].span, c[3].span}, p, {ceil_div(items, local)},
                 {"qk_norm_rope", shape_string(qkv.shape), 14.0 * items * d, 16.0 * items * d});
  }
}

}  // namespace vge::ops

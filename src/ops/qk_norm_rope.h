#pragma once
// Per-head pre-steps of VGGT's attention (shaders/qk_norm_rope.comp and its host
// RoPE table, rope_table): qk-norm (LayerNorm over head_dim of q and k) then 2D RoPE, in place
// on the fused QKV buffer.
#include <cstdint>
#include <vector>

#include "runtime/recorder.h"
#include "runtime/tensor.h"

namespace vge::ops {

struct QkNormRopePush {
  uint32_t tokens, tokens_per_frame, patch_start, grid_w, heads, head_dim, max_pos;
  float eps;
  uint32_t flags;
  uint32_t qkv_first, token0;  // the chunk's first token: float index in the binding, index in the sequence
};
static_assert(sizeof(QkNormRopePush) <= 128);

// RotaryPositionEmbedding2D tables for one half of a head (dim = head_dim / 2), in fp32
// exactly as the official code: inv_freq = 1 / base^(arange(0, dim, 2) / dim),
// angles = pos ⊗ inv_freq, cat(angles, angles). Returns [cos (max_pos×dim), sin (max_pos×dim)].
std::vector<float> rope_table(int64_t head_dim, int64_t max_pos, float base);

struct TokenGrid {
  int64_t tokens_per_frame = 0;  // P (special + patches)
  int64_t patch_start = 0;       // special tokens before the patches (at RoPE position 0)
  int64_t grid_w = 1;            // patches per row
};

// qkv [.., tokens, 3C] in place. q_norm/k_norm: [2*head_dim] = weight then bias (null: no
// qk-norm). rope: table from rope_table() (null: no RoPE).
void qk_norm_rope(Recorder& rec, const TensorView& qkv, int64_t heads, const TensorView* q_norm,
                  const TensorView* k_norm, float eps, const TensorView* rope, int64_t max_pos, const TokenGrid& grid);

}  // namespace vge::ops

#pragma once
// Fused multi-head attention (shaders/attention.comp): softmax(Q·Kᵀ·scale)·V with
// an online fp32 softmax, batched over frames × heads (frame attention) or over
// heads across all tokens (global attention). Memory O(N·d): no score matrix.
// Bindings: the output is split by batches or query rows (ops/row_chunks.h); Q, K and V cannot
// split by rows (every query reads every key) and are bound whole, as vec4 texel buffers where
// they fit maxTexelBufferElements, else as storage buffers; where neither holds them (MoltenVK and
// the spec minimum: 65,536 texels, 128 MiB, passed by the fused QKV of 8 frames of 518²) the op
// copies groups of heads out into tensors that fit and attends group by group. Only a single head
// of one batch larger than a binding is refused (~500,000 tokens of head_dim 64 at 128 MiB).
#include <cstdint>

#include "runtime/recorder.h"
#include "runtime/tensor.h"

namespace vge::ops {

struct AttentionPush {
  uint32_t nq, nk;
  uint32_t q_base, q_tstride, q_bstride;
  uint32_t k_base, k_tstride, k_bstride;
  uint32_t v_base, v_tstride, v_bstride;
  uint32_t o_base, o_tstride, o_bstride;
  float scale;
};
static_assert(sizeof(AttentionPush) <= 128);

// Rows of heads inside a buffer: element (b, t, h, i) is at float index
// base + b*bstride + t*tstride + h*head_dim + i of `data`.
struct HeadRows {
  TensorView data;
  int64_t base = 0, tstride = 0, bstride = 0;
};

struct AttentionShape {
  int64_t batches = 1, nq = 0, nk = 0, heads = 1, head_dim = 64;
};

// Any head_dim in [1, 256]: heads that are not a multiple of 4 floats are zero-padded inside the op.
void attention(Recorder& rec, const AttentionShape& shape, const HeadRows& q, const HeadRows& k,
               const HeadRows& v, const HeadRows& o, float scale);

// The fused QKV layout of nn.Linear(C, 3C) followed by
// reshape(B, N, 3, heads, head_dim): qkv [B, N, 3C] → o [B, N, C].
void attention_qkv(Recorder& rec, const TensorView& qkv, int64_t heads, const TensorView& o);

}  // namespace vge::ops

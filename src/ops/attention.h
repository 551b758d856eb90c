#pragma once
// Fused multi-head attention (shaders/attention.comp): softmax(Q·Kᵀ·scale)·V with
// an online fp32 softmax, batched over frames × heads (frame attention) or over
// heads across all tokens (global attention). Memory O(N·d): no score matrix.
// Bindings: the output is split by batches or query rows (ops/row_chunks.h); Q, K and V cannot
// split (every query reads every key) and are bound whole as vec4 texel buffers, so the fused
// QKV must fit maxTexelBufferElements texels (lavapipe: 2 GiB, global attention of ~160 frames at
// 518²); past that the recorder's error names the kernel and the size.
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

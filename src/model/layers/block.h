#pragma once
// The transformer building blocks of vggt/layers (and DINOv2's): nn.Linear,
// nn.LayerNorm, LayerScale, Mlp, Attention (optional qk-norm and 2D RoPE) and
// Block = x + ls1(attn(norm1(x))), then x + ls2(mlp(norm2(x))). Each holds the
// device weights of its official-name prefix and records its dispatches.
#include <string>

#include "model/weights.h"
#include "ops/gemm.h"
#include "ops/qk_norm_rope.h"
#include "runtime/recorder.h"

namespace vge::model {

// nn.Linear: weight [out, in] (fp32 or quantised: Weights::gemm), bias [out] (optional).
struct Linear {
  const ops::GemmWeight* weight = nullptr;
  const Tensor* bias = nullptr;
  int64_t in = 0, out = 0;

  static Linear load(Weights& w, const std::string& prefix, bool has_bias = true);
  void forward(Recorder& rec, const TensorView& x, const TensorView& y, ops::Activation act = ops::Activation::None) const;
  // x_res += gamma ⊙ (x·Wᵀ + b), fused in the GEMM epilogue (Block's `x = x + ls(...)`; gamma may be null).
  void forward_residual(Recorder& rec, const TensorView& x, const TensorView& x_res, const Tensor* gamma) const;
};

// nn.LayerNorm(dim, eps): weight, bias [dim].
struct LayerNorm {
  const Tensor* weight = nullptr;
  const Tensor* bias = nullptr;
  float eps = 1e-5f;

  static LayerNorm load(Weights& w, const std::string& prefix, float eps);
  void forward(Recorder& rec, const TensorView& x, const TensorView& y) const;
};

// Mlp: fc1 → GELU (erf) → fc2.
struct Mlp {
  Linear fc1, fc2;
  static Mlp load(Weights& w, const std::string& prefix, bool bias = true);
};

// Where RoPE positions come from (aggregator tokens: special tokens at 0, patches at row/col + 1).
struct RopeContext {
  const Tensor* table = nullptr;  // ops::rope_table(head_dim, max_pos, base)
  int64_t max_pos = 0;
  ops::TokenGrid grid;
};

// Scratch tensors a Block needs for `rows` tokens of width C (reused across blocks). Only the
// fused QKV spans every token (attention reads all keys); the rest of the block is row-wise
// (norms, projections, the MLP), so it runs in chunks of `chunk_rows` tokens through small
// buffers: at S = 32, 518×392 (33312 tokens) the MLP hidden state alone would be 545 MB.
// Chunking does not change a value: every output row is computed exactly as unchunked.
struct BlockWorkspace {
  Tensor qkv, normed, attn, hidden;
  int64_t rows = 0, chunk_rows = 0;
  // min_chunk_rows: the longest batch entry a frame-attention call holds (its tokens go in one
  // chunk); chunks default to 8192 tokens (hidden state ≤ 128 MiB at VGGT-1B's width).
  BlockWorkspace(Context& ctx, int64_t rows, int64_t C, int64_t hidden_dim, int64_t min_chunk_rows = 1);
};

// vggt/layers/block.py Block (and DINOv2's NestedTensorBlock: the same math).
struct Block {
  LayerNorm norm1, norm2;
  Linear qkv, proj;                     // attn.qkv, attn.proj
  const Tensor* q_norm_params = nullptr;  // attn.q_norm [weight | bias] packed for the kernel (qk_norm=True)
  const Tensor* k_norm_params = nullptr;  // attn.k_norm, same
  float qk_eps = 1e-5f;                   // nn.LayerNorm(head_dim) default eps
  const Tensor* ls1 = nullptr;          // ls1.gamma [C] (null: no LayerScale)
  const Tensor* ls2 = nullptr;
  Mlp mlp;
  int64_t dim = 0, heads = 0;

  static Block load(Weights& w, const std::string& prefix, int64_t dim, int64_t heads, float eps, bool qk_norm,
                    bool layer_scale);
  // x [batches, tokens, C] in place; attention within each batch entry.
  void forward(Recorder& rec, const TensorView& x, BlockWorkspace& ws, const RopeContext* rope) const;
};

}  // namespace vge::model

#include "model/layers/block.h"

#include <cmath>

#include "ops/attention.h"
#include "ops/elementwise.h"
#include "ops/layer_norm.h"
#include "runtime/vk_check.h"

namespace vge::model {

Linear Linear::load(Weights& w, const std::string& prefix, bool has_bias) {
  Linear l;
  if (w.shape(prefix + ".weight").size() != 2)
    throw Error(w.file().path().string() + ": " + prefix + ".weight: got " + shape_string(w.shape(prefix + ".weight")) +
                ", expected [out, in]");
  l.weight = &w.gemm(prefix + ".weight", quant::GemmLayout::Linear);
  l.out = l.weight->N;
  l.in = l.weight->K;
  if (has_bias) l.bias = &w.get(prefix + ".bias", {l.out});
  return l;
}

void Linear::forward(Recorder& rec, const TensorView& x, const TensorView& y, ops::Activation act) const {
  const TensorView b = bias ? bias->view() : TensorView{};
  ops::linear(rec, x, *weight, bias ? &b : nullptr, y, act);
}

void Linear::forward_residual(Recorder& rec, const TensorView& x, const TensorView& x_res, const Tensor* gamma) const {
  const TensorView b = bias ? bias->view() : TensorView{}, g = gamma ? gamma->view() : TensorView{};
  ops::LinearEpilogue epi;
  epi.residual = &x_res;
  epi.gamma = gamma ? &g : nullptr;
  ops::linear(rec, x, *weight, bias ? &b : nullptr, x_res, epi);
}

LayerNorm LayerNorm::load(Weights& w, const std::string& prefix, float eps) {
  LayerNorm n;
  n.weight = &w.get(prefix + ".weight");
  n.bias = &w.get(prefix + ".bias", n.weight->shape());
  n.eps = eps;
  return n;
}

void LayerNorm::forward(Recorder& rec, const TensorView& x, const TensorView& y) const {
  const TensorView wv = weight->view(), bv = bias->view();
  ops::layer_norm(rec, x, &wv, &bv, eps, y);
}

Mlp Mlp::load(Weights& w, const std::string& prefix, bool bias) {
  return Mlp{Linear::load(w, prefix + ".fc1", bias), Linear::load(w, prefix + ".fc2", bias)};
}

BlockWorkspace::BlockWorkspace(Context& ctx, int64_t r, int64_t C, int64_t hidden_dim, int64_t min_chunk_rows)
    : rows(r), chunk_rows(std::min(r, std::max<int64_t>(8192, min_chunk_rows))) {
  qkv = Tensor(ctx, {r, 3 * C}, DType::F32, "block.qkv");
  normed = Tensor(ctx, {chunk_rows, C}, DType::F32, "block.normed");
  attn = Tensor(ctx, {chunk_rows, C}, DType::F32, "block.attn");
  hidden = Tensor(ctx, {chunk_rows, hidden_dim}, DType::F32, "block.mlp_hidden");
}

Block Block::load(Weights& w, const std::string& p, int64_t dim, int64_t heads, float eps, bool qk_norm,
                  bool layer_scale) {
  Block b;
  b.dim = dim;
  b.heads = heads;
  b.norm1 = LayerNorm::load(w, p + ".norm1", eps);
  b.norm2 = LayerNorm::load(w, p + ".norm2", eps);
  b.qkv = Linear::load(w, p + ".attn.qkv");
  b.proj = Linear::load(w, p + ".attn.proj");
  b.mlp = Mlp::load(w, p + ".mlp");
  if (b.qkv.out != 3 * dim || b.qkv.in != dim)
    throw Error(w.file().path().string() + ": " + p + ".attn.qkv.weight: got " + shape_string({b.qkv.out, b.qkv.in}) +
                ", expected " + shape_string({3 * dim, dim}));
  if (qk_norm) {
    // q_norm/k_norm are nn.LayerNorm(head_dim) (eps 1e-5); the kernel takes [weight | bias].
    const int64_t d = dim / heads;
    auto pack = [&](const std::string& m) -> const Tensor* {
      auto wt = w.host(m + ".weight"), bs = w.host(m + ".bias");
      if (int64_t(wt.size()) != d || int64_t(bs.size()) != d)
        throw Error(w.file().path().string() + ": " + m + ".weight: expected [" + std::to_string(d) + "]");
      wt.insert(wt.end(), bs.begin(), bs.end());
      return &w.derived(m + ".packed", {2 * d}, wt);
    };
    b.q_norm_params = pack(p + ".attn.q_norm");
    b.k_norm_params = pack(p + ".attn.k_norm");
  }
  if (layer_scale) {
    b.ls1 = &w.get(p + ".ls1.gamma", {dim});
    b.ls2 = &w.get(p + ".ls2.gamma", {dim});
  }
  return b;
}

void Block::forward(Recorder& rec, const TensorView& x, BlockWorkspace& ws, const RopeContext* rope) const {
  if (x.shape.size() != 3 || x.shape[2] != dim) throw Error("Block: x must be [B, N, " + std::to_string(dim) + "]");
  const int64_t B = x.shape[0], N = x.shape[1], M = B * N, C = dim, d = dim / heads;
  if (M > ws.rows) throw Error("Block: workspace too small");
  // Chunks of whole batch entries (frame attention: a frame's queries attend to its own keys), or
  // of query rows when there is one entry (global attention: every chunk reads all keys).
  if (B > 1 && N > ws.chunk_rows)
    throw Error("Block: the workspace chunk (" + std::to_string(ws.chunk_rows) + " tokens) is shorter than one batch entry (" +
                std::to_string(N) + ")");
  const int64_t chunk = B > 1 ? ws.chunk_rows / N * N : ws.chunk_rows;
  const TensorView x2 = x.reshaped({M, C}), qkv_v = ws.qkv.view().rows(0, M);

  // q, k, v = qkv(norm1(x)) for every token, then qk-norm and RoPE in place.
  for (int64_t m0 = 0; m0 < M; m0 += chunk) {
    const int64_t n = std::min(chunk, M - m0);
    const TensorView normed = ws.normed.view().rows(0, n);
    norm1.forward(rec, x2.rows(m0, n), normed);
    qkv.forward(rec, normed, qkv_v.rows(m0, n));
  }
  if (q_norm_params || rope) {
    const TensorView qn = q_norm_params ? q_norm_params->view() : TensorView{}, kn = k_norm_params ? k_norm_params->view() : TensorView{};
    const TensorView table = rope ? rope->table->view() : TensorView{};
    ops::qk_norm_rope(rec, qkv_v, heads, q_norm_params ? &qn : nullptr, k_norm_params ? &kn : nullptr, qk_eps,
                      rope ? &table : nullptr, rope ? rope->max_pos : 0, rope ? rope->grid : ops::TokenGrid{});
  }
  // Per chunk of queries: x += ls1(proj(attn)), then x += ls2(mlp(norm2(x))) — both row-wise, and
  // the residual updates x, never the keys and values the next chunk reads.
  const float scale = 1.0f / std::sqrt(float(d));
  for (int64_t m0 = 0; m0 < M; m0 += chunk) {
    const int64_t n = std::min(chunk, M - m0);
    const TensorView att = ws.attn.view().rows(0, n), normed = ws.normed.view().rows(0, n),
                     hid = ws.hidden.view().rows(0, n).reshaped({n, mlp.fc1.out}), xs = x2.rows(m0, n);
    const int64_t row0 = m0 * 3 * C;  // float index of the chunk's first token in qkv
    ops::AttentionShape s;
    if (B > 1) {  // whole entries m0 / N ... : queries and keys of the same entries
      s = {n / N, N, N, heads, d};
      ops::attention(rec, s, {ws.qkv, row0, 3 * C, N * 3 * C}, {ws.qkv, row0 + C, 3 * C, N * 3 * C},
                     {ws.qkv, row0 + 2 * C, 3 * C, N * 3 * C}, {ws.attn, 0, C, N * C}, scale);
    } else {  // query rows m0 .. m0 + n of the one entry, against all its keys
      s = {1, n, N, heads, d};
      ops::attention(rec, s, {ws.qkv, row0, 3 * C, 0}, {ws.qkv, C, 3 * C, 0}, {ws.qkv, 2 * C, 3 * C, 0},
                     {ws.attn, 0, C, 0}, scale);
    }
    proj.forward_residual(rec, att, xs, ls1);  // x += ls1 ⊙ proj(att), one fused GEMM epilogue
    norm2.forward(rec, xs, normed);
    mlp.fc1.forward(rec, normed, hid, ops::Activation::Gelu);
    mlp.fc2.forward_residual(rec, hid, xs, ls2);  // x += ls2 ⊙ fc2(hid)
  }
}

}  // namespace vge::model

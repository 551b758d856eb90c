#include "model/heads/track_modules/modules.h"

#include <cmath>

#include "ops/attention.h"
#include "runtime/vk_check.h"

namespace vge::model::track {

namespace {
constexpr float kLayerNormEps = 1e-5f;  // nn.LayerNorm default

ops::HeadRows head_rows(const TensorView& t, int64_t first_col, const SeqLayout& s) {
  const int64_t width = t.shape.back();
  return {t, first_col, s.token_step * width, s.batch_step * width};
}

// softmax(q·kᵀ/√d)·v per sequence and head; q rows laid out by `qs`, k/v by `ks`.
void attend(Recorder& rec, const ops::HeadRows& q, const ops::HeadRows& k, const ops::HeadRows& v,
            const ops::HeadRows& o, const SeqLayout& qs, const SeqLayout& ks, int64_t heads, int64_t dim) {
  if (qs.batches != ks.batches) throw Error("track attention: query and key batches differ");
  ops::AttentionShape shape{qs.batches, qs.len, ks.len, heads, dim / heads};
  ops::attention(rec, shape, q, k, v, o, 1.f / std::sqrt(float(dim / heads)));
}

void check_rows(const TensorView& x, const SeqLayout& s, int64_t dim, const char* what) {
  if (x.shape.size() != 2 || x.shape[1] != dim || x.shape[0] != s.batches * s.len)
    throw Error(std::string("track ") + what + ": rows " + shape_string(x.shape) + " do not hold " +
                std::to_string(s.batches) + "x" + std::to_string(s.len) + " tokens of width " + std::to_string(dim));
}

// Mlp: x += fc2(GELU(fc1(norm2(x)))).
void mlp_residual(Recorder& rec, const LayerNorm& norm2, const Mlp& mlp, const TensorView& x, AttnWorkspace& ws) {
  const int64_t M = x.shape[0];
  const TensorView normed = ws.context.view().rows(0, M), hid = ws.hidden.view().rows(0, M);
  norm2.forward(rec, x, normed);
  mlp.fc1.forward(rec, normed, hid, ops::Activation::Gelu);
  mlp.fc2.forward_residual(rec, hid, x, nullptr);
}
}  // namespace

AttnWorkspace::AttnWorkspace(Context& ctx, int64_t r, int64_t C, int64_t hidden_dim)
    : q(ctx, {r, 3 * C}, DType::F32, "track.attn.qkv"),
      kv(ctx, {r, 2 * C}, DType::F32, "track.attn.kv"),
      attn(ctx, {r, C}, DType::F32, "track.attn.out"),
      context(ctx, {r, C}, DType::F32, "track.attn.normed"),
      hidden(ctx, {r, hidden_dim}, DType::F32, "track.mlp_hidden"),
      rows(r) {}

MultiheadAttention MultiheadAttention::load(Weights& w, const std::string& p, int64_t dim, int64_t heads, bool split) {
  MultiheadAttention a;
  a.dim = dim;
  a.heads = heads;
  const std::string wn = p + ".in_proj_weight", bn = p + ".in_proj_bias";
  if (w.shape(wn) != Shape({3 * dim, dim}))
    throw Error(w.file().path().string() + ": " + wn + ": got " + shape_string(w.shape(wn)) + ", expected " +
                shape_string({3 * dim, dim}));
  if (dim % heads != 0) throw Error(p + ": embed_dim " + std::to_string(dim) + " is not divisible by num_heads");
  if (split) {
    // Cross attention projects queries and keys/values from different inputs: split the rows.
    const auto wt = w.host(wn), bs = w.host(bn);
    const auto q_rows = std::vector<float>(wt.begin(), wt.begin() + dim * dim);
    const auto kv_rows = std::vector<float>(wt.begin() + dim * dim, wt.end());
    a.q_weight = std::make_shared<ops::GemmWeight>(w.derived(wn + ".q", {dim, dim}, q_rows).view());
    a.kv_weight = std::make_shared<ops::GemmWeight>(w.derived(wn + ".kv", {2 * dim, dim}, kv_rows).view());
    a.q_proj = {a.q_weight.get(), &w.derived(bn + ".q", {dim}, std::vector<float>(bs.begin(), bs.begin() + dim)), dim, dim};
    a.kv_proj = {a.kv_weight.get(), &w.derived(bn + ".kv", {2 * dim}, std::vector<float>(bs.begin() + dim, bs.end())),
                 dim, 2 * dim};
  } else {
    a.in_proj = {&w.gemm(wn, quant::GemmLayout::Linear), &w.get(bn, {3 * dim}), dim, 3 * dim};
  }
  a.out_proj = Linear::load(w, p + ".out_proj");
  return a;
}

AttnBlock AttnBlock::load(Weights& w, const std::string& p, int64_t dim, int64_t heads) {
  AttnBlock b;
  b.norm1 = LayerNorm::load(w, p + ".norm1", kLayerNormEps);
  b.norm2 = LayerNorm::load(w, p + ".norm2", kLayerNormEps);
  b.attn = MultiheadAttention::load(w, p + ".attn", dim, heads, false);
  b.mlp = Mlp::load(w, p + ".mlp");
  return b;
}

void AttnBlock::forward(Recorder& rec, const TensorView& x, const SeqLayout& seq, AttnWorkspace& ws) const {
  const int64_t C = attn.dim, M = x.shape.empty() ? 0 : x.shape[0];
  check_rows(x, seq, C, "AttnBlock");
  if (M > ws.rows) throw Error("track AttnBlock: workspace too small");
  const TensorView qkv = ws.q.view().rows(0, M), o = ws.attn.view().rows(0, M);
  norm1.forward(rec, x, x);  // x = norm1(x): the residual below adds to the normalised x
  attn.in_proj.forward(rec, x, qkv);
  attend(rec, head_rows(qkv, 0, seq), head_rows(qkv, C, seq), head_rows(qkv, 2 * C, seq), head_rows(o, 0, seq), seq,
         seq, attn.heads, C);
  attn.out_proj.forward_residual(rec, o, x, nullptr);
  mlp_residual(rec, norm2, mlp, x, ws);
}

CrossAttnBlock CrossAttnBlock::load(Weights& w, const std::string& p, int64_t dim, int64_t heads) {
  CrossAttnBlock b;
  b.norm1 = LayerNorm::load(w, p + ".norm1", kLayerNormEps);
  b.norm_context = LayerNorm::load(w, p + ".norm_context", kLayerNormEps);
  b.norm2 = LayerNorm::load(w, p + ".norm2", kLayerNormEps);
  b.cross_attn = MultiheadAttention::load(w, p + ".cross_attn", dim, heads, true);
  b.mlp = Mlp::load(w, p + ".mlp");
  return b;
}

void CrossAttnBlock::forward(Recorder& rec, const TensorView& x, const SeqLayout& seq, const TensorView& context,
                             const SeqLayout& context_seq, AttnWorkspace& ws) const {
  const int64_t C = cross_attn.dim, M = x.shape.empty() ? 0 : x.shape[0], Mc = context.shape.empty() ? 0 : context.shape[0];
  check_rows(x, seq, C, "CrossAttnBlock x");
  check_rows(context, context_seq, C, "CrossAttnBlock context");
  if (M > ws.rows || Mc > ws.rows) throw Error("track CrossAttnBlock: workspace too small");
  const TensorView kv = ws.kv.view().rows(0, Mc), ctx_n = ws.context.view().rows(0, Mc), o = ws.attn.view().rows(0, M);
  norm1.forward(rec, x, x);  // x = norm1(x), as the reference
  norm_context.forward(rec, context, ctx_n);
  const TensorView q_only = ws.q.view().reshaped({ws.rows * 3, C}).rows(0, M);  // [M, C] in the qkv scratch
  cross_attn.q_proj.forward(rec, x, q_only);
  cross_attn.kv_proj.forward(rec, ctx_n, kv);
  attend(rec, head_rows(q_only, 0, seq), head_rows(kv, 0, context_seq), head_rows(kv, C, context_seq),
         head_rows(o, 0, seq), seq, context_seq, cross_attn.heads, C);
  cross_attn.out_proj.forward_residual(rec, o, x, nullptr);
  mlp_residual(rec, norm2, mlp, x, ws);
}

}  // namespace vge::model::track

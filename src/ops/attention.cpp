#include "ops/attention.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "ops/common.h"
#include "ops/operand_reads.h"
#include "ops/row_chunks.h"
#include "ops/copy_rows.h"

namespace vge::ops {

namespace {
// Queries per workgroup and keys per lane per block (`bench attention`, Mesa 22.3 llvmpipe,
// AVX-512 Zen 4, 16 heads of 64): every K/V texel fetch is a call on llvmpipe, so more query rows
// per fetch pay even though their registers spill. At 8 lanes (1374 tokens): R = 4: 31, 8: 40,
// 16: 49, 32: 49 GFLOP/s, KT = 2 nothing at R = 16 then; at 16 lanes (session 13, 1041 tokens as
// one 518×392 frame, GFLOP/s of 2-3 runs): R16 KT1 54-61, R16 KT2 62-67, R24 KT2 77-79,
// R32 KT2 74-82 (also 2082 and 4164 tokens, 2 batches, head_dim 128: 1.09-1.33x R16 KT1),
// R32 KT4 3.5 and R48/R64 8-11 (spilled past what the JIT copes with); at 8 lanes R32 KT2 55
// against R16 KT1 47, at 4 lanes R16 KT2 32 against 27. R32 costs ~2 s more compile once per
// machine (3.4 s vs 1.2 s cold). So R = 32 where a lane holds at most 2 vec4 chunks of a head
// (DC ≤ 2: 16 lanes and head_dim ≤ 128), else 16; KT = 2. VGGT_EDGE_ATTN_ROWS /
// VGGT_EDGE_ATTN_KEYS override them for experiments (ctx.kernel_options()).
// GPUs keep registers for occupancy instead (4 rows, 1 key, not yet measured on one).
uint32_t queries_per_group(const Context& ctx, uint32_t lanes, int64_t head_dim) {
  if (const uint32_t rows = ctx.kernel_options().attention_rows) return rows;
  if (ctx.caps().vk_type != VK_PHYSICAL_DEVICE_TYPE_CPU) return 4;
  const int64_t chunks_per_lane = (head_dim / 4 + lanes - 1) / lanes;
  return lanes >= 16 && chunks_per_lane <= 2 ? 32 : 16;
}
uint32_t keys_per_lane(const Context& ctx) {
  if (const uint32_t keys = ctx.kernel_options().attention_keys) return keys;
  return ctx.caps().vk_type == VK_PHYSICAL_DEVICE_TYPE_CPU ? 2 : 1;
}

void check_rows(const HeadRows& r, const AttentionShape& s, int64_t tokens, const char* name, bool texel) {
  require_f32(r.data, "attention", name);
  const int64_t last = r.base + (s.batches - 1) * r.bstride + (tokens - 1) * r.tstride + s.heads * s.head_dim;
  require(last <= r.data.numel(), "attention",
          std::string(name) + " rows reach float " + std::to_string(last) + " of a buffer of " +
              std::to_string(r.data.numel()));
  if (texel)
    require(r.base % 4 == 0 && r.tstride % 4 == 0 && r.bstride % 4 == 0, "attention",
            std::string(name) + " offsets and strides must be multiples of 4 floats (vec4 texels)");
  require(last < (int64_t(1) << 32), "attention", std::string(name) + ": indices beyond 32 bits");
}
}  // namespace

void attention(Recorder& rec, const AttentionShape& s, const HeadRows& q, const HeadRows& k, const HeadRows& v,
               const HeadRows& o, float scale);

namespace {

// head_dim not a multiple of 4 (the kernel reads heads as vec4 texels): q, k and v are copied into
// zero-padded heads of the next multiple of 4 and the padded output's first head_dim columns are
// copied back. Zero columns add nothing to q·k, and the padded V columns only reach the padded
// output columns, which are dropped; the scale stays the caller's (1/sqrt(head_dim)).
void attention_padded(Recorder& rec, const AttentionShape& s, const HeadRows& q, const HeadRows& k,
                      const HeadRows& v, const HeadRows& o, float scale) {
  Context& ctx = rec.ctx();
  const int64_t d = s.head_dim, dp = (d + 3) / 4 * 4;
  auto padded = [&](const HeadRows& src, int64_t tokens, const char* name) {
    const std::vector<float> zeros(size_t(s.batches * tokens * s.heads * dp), 0.f);
    Tensor t = Tensor::from_host(ctx, {s.batches * tokens, s.heads * dp}, zeros.data(), std::string("attention.padded_") + name);
    for (int64_t b = 0; b < s.batches; ++b)
      for (int64_t h = 0; h < s.heads; ++h)
        copy_rows(rec, src.data, src.base + b * src.bstride + h * d, src.tstride, t, (b * tokens * s.heads + h) * dp,
                  s.heads * dp, tokens, d);
    return t;
  };
  Tensor qp = padded(q, s.nq, "q"), kp = padded(k, s.nk, "k"), vp = padded(v, s.nk, "v");
  Tensor op(ctx, {s.batches * s.nq, s.heads * dp}, DType::F32, "attention.padded_o");
  const int64_t ts = s.heads * dp;
  AttentionShape sp = s;
  sp.head_dim = dp;
  attention(rec, sp, {qp, 0, ts, s.nq * ts}, {kp, 0, ts, s.nk * ts}, {vp, 0, ts, s.nk * ts}, {op, 0, ts, s.nq * ts}, scale);
  for (int64_t b = 0; b < s.batches; ++b)
    for (int64_t h = 0; h < s.heads; ++h)
      copy_rows(rec, op, (b * s.nq * s.heads + h) * dp, ts, o.data, o.base + b * o.bstride + h * d, o.tstride, s.nq, d);
  rec.hold(std::move(qp));
  rec.hold(std::move(kp));
  rec.hold(std::move(vp));
  rec.hold(std::move(op));
}

// Whether q, k and v each fit one binding of this kind bound whole (row_chunks' `whole`).
bool binds_whole(const Context& ctx, const HeadRows& q, const HeadRows& k, const HeadRows& v, VkFormat texel) {
  const int64_t limit = binding_limit_elements(ctx, DType::F32, texel);
  return q.data.numel() <= limit && k.data.numel() <= limit && v.data.numel() <= limit;
}

// Q, K or V larger than any one binding (the fused QKV of 8 frames of 518² is 129 MiB, past the
// 65,536 texels and 128 MiB of MoltenVK and of the spec minimum). Batches and heads are
// independent: batches go in chunks whose rows fit a binding, bound where they lie (frame
// attention); where one batch is too large (global attention), groups of heads are copied into
// compact [tokens, heads·head_dim] tensors that do fit, one group after another, each
// writing its columns of the output in place. Only such devices pay for the copies.
void attention_split(Recorder& rec, const AttentionShape& s, const HeadRows& q, const HeadRows& k, const HeadRows& v,
                     const HeadRows& o, float scale) {
  Context& ctx = rec.ctx();
  const int64_t limit = largest_binding_elements(ctx, DType::F32, VK_FORMAT_R32G32B32A32_SFLOAT);
  // Sub-views start on an offset either binding kind accepts.
  const int64_t align = int64_t(std::max<uint64_t>({ctx.caps().min_storage_buffer_offset_alignment,
                                                    ctx.caps().min_texel_buffer_offset_alignment, 16})) / 4;
  // Batches per chunk: the most whose rows fit one binding (aligned below the first row), for q, k and v.
  int64_t nb = s.batches;
  for (const auto& [r, tokens] : {std::pair{&q, s.nq}, {&k, s.nk}, {&v, s.nk}}) {
    const int64_t one = (tokens - 1) * r->tstride + s.heads * s.head_dim + align - 1;
    nb = std::min(nb, one > limit ? 0 : r->bstride > 0 ? (limit - one) / r->bstride + 1 : s.batches);
  }
  if (nb > 0) {
    // The rows of batches [b0, b0 + n) of r, as a view from an aligned offset at or below them.
    const auto batch_rows = [&](const HeadRows& r, int64_t b0, int64_t n, int64_t tokens) {
      const int64_t begin = r.base + b0 * r.bstride, at = int64_t(r.data.span.offset / 4);
      const int64_t from = std::max<int64_t>(0, begin - (at + begin) % align);
      const int64_t to = begin + (n - 1) * r.bstride + (tokens - 1) * r.tstride + s.heads * s.head_dim;
      return HeadRows{r.data.reshaped({r.data.numel()}).rows(from, to - from), begin - from, r.tstride, r.bstride};
    };
    for (int64_t b0 = 0; b0 < s.batches; b0 += nb) {
      const int64_t n = std::min(nb, s.batches - b0);
      attention(rec, {n, s.nq, s.nk, s.heads, s.head_dim}, batch_rows(q, b0, n, s.nq), batch_rows(k, b0, n, s.nk),
                batch_rows(v, b0, n, s.nk), {o.data, o.base + b0 * o.bstride, o.tstride, o.bstride}, scale);
    }
    return;
  }
  const int64_t d = s.head_dim, per_head = std::max(s.nq, s.nk) * d;  // floats of one head of one batch
  require(per_head <= limit, "attention",
          "one head of " + std::to_string(std::max(s.nq, s.nk)) + " tokens (" + format_bytes(uint64_t(per_head) * 4) +
              ") exceeds one binding (" + format_bytes(uint64_t(limit) * 4) + "): too many tokens for this device");
  // Heads per group: as many as fit, up to 16 MiB per copy (the three are held until the
  // recording runs; a forward near its memory budget has little more to spare).
  constexpr int64_t kGroupFloats = int64_t(16) << 18;
  const int64_t heads = std::min(s.heads, std::max<int64_t>(1, std::min(limit, kGroupFloats) / per_head));
  auto compact = [&](int64_t tokens, const char* name) {
    return Tensor(ctx, {tokens, heads * d}, DType::F32, std::string("attention.group_") + name);
  };
  Tensor qg = compact(s.nq, "q"), kg = compact(s.nk, "k"), vg = compact(s.nk, "v");
  for (int64_t b = 0; b < s.batches; ++b)
    for (int64_t h0 = 0; h0 < s.heads; h0 += heads) {
      const int64_t nh = std::min(heads, s.heads - h0), cols = nh * d;
      for (const auto& [src, dst, tokens] : {std::tuple{&q, &qg, s.nq}, {&k, &kg, s.nk}, {&v, &vg, s.nk}})
        copy_rows(rec, src->data, src->base + b * src->bstride + h0 * d, src->tstride, *dst, 0, cols, tokens, cols);
      attention(rec, {1, s.nq, s.nk, nh, d}, {qg, 0, cols, s.nq * cols}, {kg, 0, cols, s.nk * cols},
                {vg, 0, cols, s.nk * cols}, {o.data, o.base + b * o.bstride + h0 * d, o.tstride, o.bstride}, scale);
    }
  rec.hold(std::move(qg));
  rec.hold(std::move(kg));
  rec.hold(std::move(vg));
}
}  // namespace

void attention(Recorder& rec, const AttentionShape& s, const HeadRows& q, const HeadRows& k,
               const HeadRows& v, const HeadRows& o, float scale) {
  require(s.head_dim > 0 && s.head_dim <= 256, "attention",
          "head_dim must be in [1, 256] (the kernel holds a query row in registers), got " + std::to_string(s.head_dim));
  if (s.batches == 0 || s.nq == 0 || s.heads == 0) return;
  if (s.head_dim % 4 != 0) {
    require(s.nk > 0, "attention", "no keys");
    for (const auto& [r, n, name] : {std::tuple{&q, s.nq, "q"}, {&k, s.nk, "k"}, {&v, s.nk, "v"}, {&o, s.nq, "o"}})
      check_rows(*r, s, n, name, false);
    return attention_padded(rec, s, q, k, v, o, scale);
  }
  require(s.nk > 0, "attention", "no keys");
  check_rows(q, s, s.nq, "q", true);
  check_rows(k, s, s.nk, "k", true);
  check_rows(v, s, s.nk, "v", true);
  check_rows(o, s, s.nq, "o", false);

  Context& ctx = rec.ctx();
  require(ctx.caps().subgroup_shuffle, "attention", "the device lacks subgroup shuffles");
  const uint32_t S = subgroup_width(ctx);
  const uint32_t rows = queries_per_group(ctx, S, s.head_dim);
  // Q, K and V are bound whole (every query reads all keys): as vec4 texel views where all three
  // fit maxTexelBufferElements, else as storage buffers where they fit maxStorageBufferRange, else
  // (the fused QKV of 8 frames of 518² is 129 MiB, past the 65,536 texels and 128 MiB of MoltenVK and
  // of the spec minimum) by groups of heads copied out to fit.
  const VkFormat texel = VK_FORMAT_R32G32B32A32_SFLOAT;
  const bool texel_fits = binds_whole(ctx, q, k, v, texel);
  if (!texel_fits && !binds_whole(ctx, q, k, v, VK_FORMAT_UNDEFINED))
    return attention_split(rec, s, q, k, v, o, scale);
  const bool storage_reads = !texel_fits;
  const BindingKind in = read_binding(storage_reads);
  // One workgroup is one subgroup of S lanes and the shader shuffles across all of them: the
  // size is pinned and every lane must be there (Context::kernel refuses devices that cannot).
  const Kernel& kern = ctx.kernel({std::string("attention") + reads_suffix(storage_reads),
                                   {in, in, in, BindingKind::Storage},
                                   sizeof(AttentionPush),
                                   {S, rows, uint32_t(s.head_dim), keys_per_lane(ctx)},
                                   S,
                                   /*require_full_subgroups=*/true});
  const VkFormat f = storage_reads ? VK_FORMAT_UNDEFINED : texel;
  // The output binding is split by batches, or by query rows within a batch when one batch is
  // larger than a binding.
  const int64_t flops_per_query = 4 * s.nk * s.head_dim * s.heads;
  const std::string shape = std::to_string(s.batches) + "x" + std::to_string(s.heads) + "x" +
                            std::to_string(s.nq) + "x" + std::to_string(s.nk) + "x" + std::to_string(s.head_dim);
  auto record = [&](int64_t b0, int64_t nb, int64_t t0, int64_t nt, const RowChunk& c) {
    AttentionPush p{};
    p.nq = uint32_t(nt);
    p.nk = uint32_t(s.nk);
    p.q_base = uint32_t(q.base + b0 * q.bstride + t0 * q.tstride);
    p.q_tstride = uint32_t(q.tstride);
    p.q_bstride = uint32_t(q.bstride);
    p.k_base = uint32_t(k.base + b0 * k.bstride);
    p.k_tstride = uint32_t(k.tstride);
    p.k_bstride = uint32_t(k.bstride);
    p.v_base = uint32_t(v.base + b0 * v.bstride);
    p.v_tstride = uint32_t(v.tstride);
    p.v_bstride = uint32_t(v.bstride);
    p.o_base = uint32_t(c[3].first);
    p.o_tstride = uint32_t(o.tstride);
    p.o_bstride = uint32_t(o.bstride);
    p.scale = scale;
    rec.dispatch(kern, {Binding(c[0].span, texel), Binding(c[1].span, texel), Binding(c[2].span, texel), c[3].span}, p,
                 {ceil_div(nt, rows), uint32_t(s.heads), uint32_t(nb)},
                 {"attention", shape, double(flops_per_query) * nt * nb,
                  4.0 * nb * (2.0 * nt + 2.0 * s.nk) * s.heads * s.head_dim});
  };
  const int64_t row_floats = s.heads * s.head_dim, batch_floats = (s.nq - 1) * o.tstride + row_floats;
  const int64_t max_groups = ctx.caps().max_workgroup_count[2];
  if (batch_floats <= binding_limit_elements(ctx, DType::F32, VK_FORMAT_UNDEFINED)) {
    for (const RowChunk& c : row_chunks(ctx, "attention", s.batches,
                                        {whole("q", q.data, f), whole("k", k.data, f), whole("v", v.data, f),
                                         RowOperand{"o", o.data, o.base, o.bstride, batch_floats}},
                                        1, max_groups))
      record(c.first_row, c.rows, 0, s.nq, c);
  } else {
    for (int64_t b = 0; b < s.batches; ++b)
      for (const RowChunk& c : row_chunks(ctx, "attention", s.nq,
                                          {whole("q", q.data, f), whole("k", k.data, f), whole("v", v.data, f),
                                           RowOperand{"o", o.data, o.base + b * o.bstride, o.tstride, row_floats}},
                                          rows))
        record(b, 1, c.first_row, c.rows, c);
  }
}

void attention_qkv(Recorder& rec, const TensorView& qkv, int64_t heads, const TensorView& o) {
  require(qkv.shape.size() == 3 && qkv.shape[2] % 3 == 0, "attention_qkv",
          "qkv must be [B, N, 3C], got " + shape_string(qkv.shape));
  const int64_t B = qkv.shape[0], N = qkv.shape[1], C = qkv.shape[2] / 3;
  require(heads > 0 && C % heads == 0, "attention_qkv", "C=" + std::to_string(C) + " not divisible by heads");
  require(o.shape == Shape({B, N, C}), "attention_qkv",
          "o must be " + shape_string({B, N, C}) + ", got " + shape_string(o.shape));
  const int64_t d = C / heads;
  AttentionShape s{B, N, N, heads, d};
  const HeadRows q{qkv, 0, 3 * C, N * 3 * C}, k{qkv, C, 3 * C, N * 3 * C}, v{qkv, 2 * C, 3 * C, N * 3 * C};
  attention(rec, s, q, k, v, HeadRows{o, 0, C, N * C}, 1.0f / std::sqrt(float(d)));
}

}  // namespace vge::ops

#version 450
// Linear layer, nn.Linear layout, weights in fp32 / fp16 / int8 / int8 groups / int4, fp32 accumulation:
//   Y[M,N] = epilogue(X[M,K] · Ŵ[N,K]ᵀ)        Ŵ = dequantised W (in registers, never in memory)
//   epilogue (common/gemm_epilogue.glsl): (+ bias) (GELU | ReLU) (· γ) (+ R: residual, may alias Y)
// Reproduces: torch.nn.functional.linear(x, weight, bias) (+ nn.GELU() / nn.ReLU())
//             (+ x + ls(y): vggt/layers/block.py's residual after attn.proj and mlp.fc2).
//
// CPU-style register blocking for llvmpipe (LAVAPIPE_NOTES, and the issue-3 note on Mesa 22.3:
// subgroupBroadcast/subgroupAdd and storage-buffer accesses are per-lane loops there, texel
// fetches are vector gathers). A workgroup is one subgroup of S lanes; it owns TM rows ×
// TN·S columns, lane l the columns n0 + j·S + l (j < TN), each computed over the whole K by that
// lane alone: no cross-lane traffic at all. K is walked in chunks of one weight texel (KC
// values); in each block of S chunks lane l visits chunk (s + l) mod S at step s, so at any step
// the S lanes fetch S different X chunks (a full gather, no redundant loads) and every lane
// still sees every chunk once. Each X value feeds TN FMAs, each weight value TM.
//
// Weight layout: rows (w_words per output row, padded with zeros to whole texels), or with
// WPACKED the rotation's own order, so that the S lanes' texels of one step are adjacent (one
// 128/256-byte run instead of S rows apart): rows grouped in blocks of S (N padded with zero
// rows), each row padded to a multiple of S texels (w_words/4 of them), and
//   texel[((n / S)·(w_words/4) + b·S + s)·S + n % S] = W texel (row n, chunk b·S + (s + n) mod S)
// (ops::pack_rotated).
// Weight formats (defines); a weight texel is 16 bytes of one output row:
//   WFMT_F32  RGBA32F,  4 fp32                          Ŵ = w
//   WFMT_F16  RGBA32UI, 8 fp16 (2 per uint, low first)  Ŵ = w
//   WFMT_I8   RGBA32UI, 16 int8 (4 per uint, low first) Ŵ = q·s[n] + μ[n]: s, μ in the epilogue
//                                                       (Σk x·Ŵ = s·Σk x·q + μ·Σk x, Σk x from binding 8)
//   WFMT_I8G  RGBA32UI, 16 int8, groups of G (a multiple of 16) along K: Ŵ = q·s[n,g], s an fp32
//             per group (binding 2, bit-cast); a texel lies in one group, so one scale per step
//   WFMT_I4   RGBA32UI, 32 int4 (8 per uint, low first, two's complement -8..7), groups of G
//             (a multiple of 32) along K: Ŵ = q·s[n,g] + o[n,g], (s, o) = one half2 per group
//
// Activations (X, R, Y), fp32 accumulation whatever their storage:
//   X         an fp32 tensor as an RGBA32F view, an fp16 one as RGBA16F: the sampler converts,
//             so this shader reads vec4 either way (no variant)
//   YFMT_F16  R and Y fp16 storage (float16_t, GL_EXT_shader_16bit_storage: needs
//             storageBuffer16BitAccess); R is read as fp32, the epilogue runs in fp32 and Y is
//             rounded once at the store. Without it R and Y are fp32.
// Bindings:   0 X texels RGBA32F | RGBA16F [M*K/4] (K % 4 == 0)   1 W texels [N * w_words/4]
//             2 I4: group params R32UI [N * groups] = packHalf2x16(s, o); I8G: scales R32UI [N * groups]
//               (floatBitsToUint(s)); otherwise unused
//             3 bias [N]  4 per-channel s[0..N) | μ[0..N) (I8)  5 γ [N]  6 R [M, ldr]  7 Y [M, ldy]
//             8 I8 with μ: Σk X per row [M] (gemm_row_sum.comp, recorded just before); otherwise unused
//             (3..5 fp32 storage, 6..7 fp32 or with YFMT_F16 fp16 storage; unused ones may be
//             bound to any buffer)
// Push:       GemmPush (src/ops/gemm.h): M, N, K, ldy, ldr, w_words, groups, group_size, flags
// Spec:       0 local_size_x = S (the subgroup size), 1 TM, 2 TN (the activation is a flag)
// Dispatch:   x = ceil(M / TM), y = ceil(N / (TN·S)).
#extension GL_EXT_samplerless_texture_functions : require  // textureBuffer (samplerBuffer: invalid in SPIR-V 1.6)
#extension GL_GOOGLE_include_directive : require
#ifdef YFMT_F16
#extension GL_EXT_shader_16bit_storage : require
#endif
#extension GL_KHR_shader_subgroup_basic : require
#include "common/activations.glsl"

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint TM = 8;
layout(constant_id = 2) const uint TN = 2;
const uint S = gl_WorkGroupSize.x;

// The weight format: texel type, values per texel (KC) and how value kk of texel j dequantises.
#if defined(WFMT_F32)
#define WRAW vec4
#define KC 4
#define WVAL(j, kk) wv[j][kk]
#elif defined(WFMT_F16)
#define WRAW uvec4
#define KC 8
#define WVAL(j, kk) unpackHalf2x16(wv[j][(kk) / 2u])[(kk) % 2u]
#elif defined(WFMT_I8)
#define WRAW uvec4
#define KC 16
#define WVAL(j, kk) float(bitfieldExtract(int(wv[j][(kk) / 4u]), int(8u * ((kk) % 4u)), 8))
#elif defined(WFMT_I8G)
#define WRAW uvec4
#define KC 16
#define WVAL(j, kk) (float(bitfieldExtract(int(wv[j][(kk) / 4u]), int(8u * ((kk) % 4u)), 8)) * gsc[j])
#elif defined(WFMT_I4)
#define WRAW uvec4
#define KC 32
#define WVAL(j, kk) fma(float(bitfieldExtract(int(wv[j][(kk) / 8u]), int(4u * ((kk) % 8u)), 4)), gs[j].x, gs[j].y)
#else
#error "define one of WFMT_F32, WFMT_F16, WFMT_I8, WFMT_I4, WFMT_I8G"
#endif
#include "common/gemm_bindings.glsl"

#include "common/gemm_epilogue.glsl"

const uint KQ = KC / 4u;  // X texels (vec4) per chunk

// The k-loops of one chunk, unrolled by macros: indices must be literals (a loop llvmpipe does
// not unroll turns register arrays into per-lane scratch memory, 50x slower).
#define DQ1(j, kk) wf[j][kk] = WVAL(j, kk);
#define DQ4(j, b) DQ1(j, (b)) DQ1(j, (b) + 1u) DQ1(j, (b) + 2u) DQ1(j, (b) + 3u)
#define FM1(j, kk) a = fma(xv[(kk) / 4u][(kk) % 4u], wf[j][kk], a);
#define FM4(j, b) FM1(j, (b)) FM1(j, (b) + 1u) FM1(j, (b) + 2u) FM1(j, (b) + 3u)
#if KC == 4
#define DEQUANT_CHUNK(j) DQ4(j, 0u)
#define DOT_CHUNK(j) FM4(j, 0u)
#elif KC == 8
#define DEQUANT_CHUNK(j) DQ4(j, 0u) DQ4(j, 4u)
#define DOT_CHUNK(j) FM4(j, 0u) FM4(j, 4u)
#elif KC == 16
#define DEQUANT_CHUNK(j) DQ4(j, 0u) DQ4(j, 4u) DQ4(j, 8u) DQ4(j, 12u)
#define DOT_CHUNK(j) FM4(j, 0u) FM4(j, 4u) FM4(j, 8u) FM4(j, 12u)
#else
#define DEQUANT_CHUNK(j) DQ4(j, 0u) DQ4(j, 4u) DQ4(j, 8u) DQ4(j, 12u) DQ4(j, 16u) DQ4(j, 20u) DQ4(j, 24u) DQ4(j, 28u)
#define DOT_CHUNK(j) FM4(j, 0u) FM4(j, 4u) FM4(j, 8u) FM4(j, 12u) FM4(j, 16u) FM4(j, 20u) FM4(j, 24u) FM4(j, 28u)
#endif

float acc[TM][TN];
WRAW wv[TN];
#ifdef WFMT_I4
vec2 gs[TN];
#endif
#ifdef WFMT_I8G
float gsc[TN];
#endif
uint xrow[TM], wrow[TN], ncol[TN];
uint x_texels;  // X texels per row (K / 4)
uint lane;

// One chunk c (weight texel index within the row) for this lane. `tail`: the last, partial
// block, where c may lie past K: X texels past the row read as 0 (the fetch index is clamped,
// so it stays inside the binding), and the weight texel index is clamped into the row.
void step(uint c0, uint s, const bool tail) {
  const uint c = c0 + (s + lane) % S;
  // Weights first, then one row of X at a time: the fetches are calls on llvmpipe, so values
  // fetched early stay live across them; this order keeps TN texels + one X chunk live.
#ifdef WPACKED
  // wv already holds this step's texels (fetched one step ahead); fetch the next step's now,
  // so their cache misses overlap this step's FMAs instead of stalling them.
  const uint wc = c;
  WRAW wn[TN];
  const uint pn = min(c0 + s + 1u, pc.w_words / 4u - 1u);
  for (uint j = 0; j < TN; ++j) wn[j] = Wt_at4(wrow[j] + pn * S + lane);
#else
  const uint wc = tail ? min(c, pc.w_words / 4u - 1u) : c;
  for (uint j = 0; j < TN; ++j) wv[j] = Wt_at4(wrow[j] + wc);
#endif
#ifdef WFMT_I4
  const uint g = min((wc * 32u) / pc.group_size, pc.groups - 1u);
  for (uint j = 0; j < TN; ++j) gs[j] = unpackHalf2x16(Gt_at(ncol[j] * pc.groups + g));
#endif
#ifdef WFMT_I8G
  // Chunks past K (the tail) are zero padding: any in-range scale will do.
  const uint g = min((wc * 16u) / pc.group_size, pc.groups - 1u);
  for (uint j = 0; j < TN; ++j) gsc[j] = uintBitsToFloat(Gt_at(ncol[j] * pc.groups + g));
#endif
  // Dequantise this step's weights once (shared by the TM rows below).
  float wf[TN][KC];
  for (uint j = 0; j < TN; ++j) { DEQUANT_CHUNK(j) }
  for (uint r = 0; r < TM; ++r) {
    vec4 xv[KQ];
    for (uint q = 0; q < KQ; ++q) {
      const uint t = c * KQ + q;
      xv[q] = Xt_at4(xrow[r] + (tail ? min(t, x_texels - 1u) : t));
      if (tail && t >= x_texels) xv[q] = vec4(0.0);
    }
    for (uint j = 0; j < TN; ++j) {
      float a = acc[r][j];
      DOT_CHUNK(j)
      acc[r][j] = a;
    }
  }
#ifdef WPACKED
  for (uint j = 0; j < TN; ++j) wv[j] = wn[j];
#endif
}

void main() {
  lane = gl_SubgroupInvocationID;
  // x walks M fastest: consecutive workgroups (which llvmpipe's threads take in order) share one
  // block of weight rows, so it stays in cache while the (smaller) X rows stream.
  const uint m0 = gl_WorkGroupID.x * TM;
  const uint n0 = gl_WorkGroupID.y * (TN * S);
  x_texels = pc.K / 4u;
  for (uint r = 0; r < TM; ++r) {
    xrow[r] = min(m0 + r, pc.M - 1u) * x_texels;
    for (uint j = 0; j < TN; ++j) acc[r][j] = 0.0;
  }
  for (uint j = 0; j < TN; ++j) {
    ncol[j] = min(n0 + j * S + lane, pc.N - 1u);
#ifdef WPACKED
    // Column block of S rows, interleaved by step (see the layout above).
    wrow[j] = min(n0 / S + j, (pc.N - 1u) / S) * S * (pc.w_words / 4u);
#else
    wrow[j] = ncol[j] * (pc.w_words / 4u);
#endif
  }

#ifdef WPACKED
  for (uint j = 0; j < TN; ++j) wv[j] = Wt_at4(wrow[j] + lane);
#endif
  const uint chunks = (pc.K + KC - 1u) / KC;  // chunks holding data (the rest of a row is padding)
  const uint whole = pc.K / KC / S * S;       // chunks in blocks of S that lie entirely inside K
  if (S == 8u && KC <= 8u) {
    // Steps unrolled by hand: llvmpipe applies the loop's exec mask to every write of a
    // loop-carried value (a blend per accumulator per iteration); straight-line steps leave
    // one per block of 8 steps. (Formats with 16 or 32 k per step do not need it, and their
    // unrolled bodies grow too large for llvmpipe's shader stack.)
    for (uint c0 = 0; c0 < whole; c0 += S) {
      step(c0, 0u, false); step(c0, 1u, false); step(c0, 2u, false); step(c0, 3u, false);
      step(c0, 4u, false); step(c0, 5u, false); step(c0, 6u, false); step(c0, 7u, false);
    }
  } else {
    for (uint c0 = 0; c0 < whole; c0 += S)
      for (uint s = 0; s < S; ++s) step(c0, s, false);
  }
  for (uint c0 = whole; c0 < chunks; c0 += S)
    for (uint s = 0; s < S; ++s) step(c0, s, true);

  // The epilogue column by column: each column's operands (bias, γ, the int8 scale and mean) are
  // loaded once for the TM rows, each row's Σk X once for the TN columns.
#ifdef WFMT_I8
  float rsum[TM];
  for (uint r = 0; r < TM; ++r)
    rsum[r] = (pc.flags & GEMM_HAS_MEAN) != 0u ? row_sums[min(m0 + r, pc.M - 1u)] : 0.0;
#endif
  for (uint j = 0; j < TN; ++j) {
    const uint n = n0 + j * S + lane;
    const GemmColumn col = gemm_column(ncol[j]);
#ifdef WFMT_I8
    const float scale = chan[ncol[j]];
    const float mean = (pc.flags & GEMM_HAS_MEAN) != 0u ? chan[pc.N + ncol[j]] : 0.0;
#endif
    for (uint r = 0; r < TM; ++r) {
      const uint m = m0 + r;
      if (m >= pc.M || n >= pc.N) continue;
      float v = acc[r][j];
#ifdef WFMT_I8
      v = fma(mean, rsum[r], v * scale);
#endif
      gemm_store_column(m, n, v, col);
    }
  }
}

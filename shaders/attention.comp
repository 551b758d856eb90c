#version 450
// Fused multi-head attention with an online (flash-style) fp32 softmax:
//   O[b, t, h, :] = softmax(Q[b, t, h, :] · K[b, :, h, :]ᵀ * scale) · V[b, :, h, :]
// Reproduces: torch.nn.functional.scaled_dot_product_attention (no mask) / the
// explicit softmax(q @ k.transpose(-2,-1) * scale) @ v fallback of vggt/dinov2.
// No N×N matrix exists anywhere: each workgroup streams the keys once.
//
// Layout: Q, K, V are rows of `*_tstride` floats per token; head h of token t
// starts at (base + b*bstride + t*tstride + h*HEAD_DIM). That reads a fused QKV
// GEMM output [tokens, 3C] in place (q/k/v differ only by base C, 2C).
//
// llvmpipe design (LAVAPIPE_NOTES): one 8-lane subgroup per workgroup, R query
// rows per workgroup, registers only. Q·Kᵀ: lane j scores key (blk + j); the
// query is held spread over the lanes (vec4 chunks) and broadcast. P·V: lane l
// owns output chunks l*DC.., p_j broadcast from lane j. Softmax statistics per
// query are subgroup-uniform (subgroupMax of the block), lane-partial sums of p.
//
// Bindings:   0 Q texels (RGBA32F)   1 K texels   2 V texels   3 O fp32 storage [.., o_tstride]
// Push:       AttentionPush (see src/ops/attention.h): sizes, strides and bases in floats, scale
// Spec:       0 local_size_x = S (subgroup size), 1 R (queries / workgroup), 2 HEAD_DIM (multiple of 4)
// Dispatch:   x = ceil(Nq / R), y = heads, z = batches (frames for frame attention, 1 for global)
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#extension GL_KHR_shader_subgroup_shuffle : require

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint R = 2;
layout(constant_id = 2) const uint HEAD_DIM = 64;

layout(binding = 0) uniform samplerBuffer Qt;
layout(binding = 1) uniform samplerBuffer Kt;
layout(binding = 2) uniform samplerBuffer Vt;
layout(std430, binding = 3) writeonly buffer O { float o[]; };

layout(push_constant) uniform Push {
  uint nq;         // query tokens per batch
  uint nk;         // key tokens per batch
  uint q_base, q_tstride, q_bstride;  // in floats (multiples of 4)
  uint k_base, k_tstride, k_bstride;
  uint v_base, v_tstride, v_bstride;
  uint o_base, o_tstride, o_bstride;  // o in floats, any alignment
  float scale;
} pc;

const uint CHUNKS = HEAD_DIM / 4u;   // vec4 chunks per head row
// Chunks per lane (lanes >= CHUNKS/DC idle in P·V when the head is small).
// gl_SubgroupSize is not a constant expression, so the lane count comes from spec 0.
const uint S = gl_WorkGroupSize.x;
const uint DC = (CHUNKS + S - 1u) / S;

vec4 fetch(samplerBuffer t, uint float_index) { return texelFetch(t, int(float_index >> 2)); }

void main() {
  const uint lane = gl_SubgroupInvocationID;
  const uint h = gl_WorkGroupID.y, b = gl_WorkGroupID.z;
  const uint q0 = gl_WorkGroupID.x * R;

  // This lane's chunks of each query row (chunk c = lane*DC + i), pre-scaled.
  vec4 q[R][DC];
  for (uint r = 0; r < R; ++r) {
    const uint t = min(q0 + r, pc.nq - 1u);
    const uint row = pc.q_base + b * pc.q_bstride + t * pc.q_tstride + h * HEAD_DIM;
    for (uint i = 0; i < DC; ++i) {
      const uint c = min(lane * DC + i, CHUNKS - 1u);
      q[r][i] = fetch(Qt, row + 4u * c) * pc.scale;
    }
  }

  vec4 acc[R][DC];
  float m[R], l[R];
  for (uint r = 0; r < R; ++r) {
    m[r] = -3.402823466e38;
    l[r] = 0.0;
    for (uint i = 0; i < DC; ++i) acc[r][i] = vec4(0.0);
  }

  const uint k_head = pc.k_base + b * pc.k_bstride + h * HEAD_DIM;
  const uint v_head = pc.v_base + b * pc.v_bstride + h * HEAD_DIM;
  for (uint blk = 0; blk < pc.nk; blk += S) {
    // Scores of key (blk + lane) against the R queries.
    const uint key = blk + lane;
    const bool valid = key < pc.nk;
    const uint krow = k_head + min(key, pc.nk - 1u) * pc.k_tstride;
    float s[R];
    for (uint r = 0; r < R; ++r) s[r] = 0.0;
    for (uint c = 0; c < CHUNKS; ++c) {
      const vec4 kv = fetch(Kt, krow + 4u * c);
      for (uint r = 0; r < R; ++r) s[r] += dot(subgroupShuffle(q[r][c % DC], c / DC), kv);
    }
    // Online softmax: rescale the running sums when the block raises the maximum.
    float p[R];
    for (uint r = 0; r < R; ++r) {
      const float sv = valid ? s[r] : -3.402823466e38;
      const float m_new = max(m[r], subgroupMax(sv));
      const float alpha = exp(m[r] - m_new);
      p[r] = valid ? exp(sv - m_new) : 0.0;
      l[r] = l[r] * alpha + p[r];  // lane-partial; summed over lanes at the end
      m[r] = m_new;
      for (uint i = 0; i < DC; ++i) acc[r][i] *= alpha;
    }
    // acc += p_j * V[key j] for the S keys of the block, lane l on its chunks.
    const uint nb = min(S, pc.nk - blk);
    for (uint j = 0; j < S; ++j) {
      if (j >= nb) break;  // uniform: the last block may be partial
      const uint vrow = v_head + (blk + j) * pc.v_tstride;
      vec4 vv[DC];
      for (uint i = 0; i < DC; ++i) vv[i] = fetch(Vt, vrow + 4u * min(lane * DC + i, CHUNKS - 1u));
      for (uint r = 0; r < R; ++r) {
        const float pj = subgroupShuffle(p[r], j);
        for (uint i = 0; i < DC; ++i) acc[r][i] += pj * vv[i];
      }
    }
  }

  for (uint r = 0; r < R; ++r) {
    const uint t = q0 + r;
    const float inv = 1.0 / subgroupAdd(l[r]);
    if (t >= pc.nq) continue;
    const uint orow = pc.o_base + b * pc.o_bstride + t * pc.o_tstride + h * HEAD_DIM;
    for (uint i = 0; i < DC; ++i) {
      const uint c = lane * DC + i;
      if (c < CHUNKS) {
        const vec4 val = acc[r][i] * inv;
        o[orow + 4u * c + 0u] = val.x;
        o[orow + 4u * c + 1u] = val.y;
        o[orow + 4u * c + 2u] = val.z;
        o[orow + 4u * c + 3u] = val.w;
      }
    }
  }
}

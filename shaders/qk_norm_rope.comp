#version 450
// In-place qk-norm and 2D RoPE on a fused QKV buffer [tokens, 3C] (C = heads*d):
//   q, k ← LayerNorm_d(q), LayerNorm_d(k)        (vggt Attention.q_norm / k_norm, per head)
//   q, k ← RoPE2D(q, pos), RoPE2D(k, pos)         (vggt.layers.rope.RotaryPositionEmbedding2D)
// RoPE: the first d/2 channels rotate by the patch row y, the last d/2 by the column x;
// within each half, rotate-half: out = x*cos + cat(-x2, x1)*sin, angle = pos * base^(-2j/(d/2)).
// Positions: token t of a frame (t = index in the frame's P tokens); t < patch_start → (0,0);
// else p = t - patch_start, (y, x) = (p / grid_w + 1, p % grid_w + 1), as the aggregator's pos + 1.
// cos/sin come from a host table built in fp32 as the official code does.
// Reproduces: vggt.layers.attention.Attention.forward's `q, k = self.q_norm(q), self.k_norm(k)`
// (qk_norm: nn.LayerNorm(head_dim) with its weight and bias, per token and head), then
// `q = self.rope(q, pos); k = self.rope(k, pos)` with vggt.layers.rope.RotaryPositionEmbedding2D:
// features split in halves (y then x), each _apply_1d_rope: angles = pos ⊗ 1/base^(arange(0, d/2, 2)/(d/2)),
// cos/sin of cat(angles, angles), out = x·cos + rotate_features(x)·sin, rotate_features = cat(-x2, x1).
// Either step can be off (flags), as with qk_norm=False / rope=None.
//
// Bindings:   0 qkv [tokens, 3C] fp32 (read-write)   1 q_norm weight,bias [2d]   2 k_norm weight,bias [2d]
//             3 rope table [max_pos, d/2] cos then [max_pos, d/2] sin (fp32)
// Push:       QkNormRopePush { uint tokens; uint tokens_per_frame; uint patch_start; uint grid_w;
//             uint heads; uint head_dim; uint max_pos; float eps; uint flags (1 norm, 2 rope);
//             uint qkv_first (float index of this chunk's first token in binding 0);
//             uint token0 (index of that token in the whole sequence: its RoPE position) }
// Spec:       0 local_size_x
// Dispatch:   x = ceil(tokens * heads * 2 / local_size_x) (one invocation per token, head, q|k),
//             once per chunk of tokens (ops/row_chunks.h)
// VEC4 (head_dim % 16 == 0, so each quarter of a head is whole vec4s; qkv_first % 4 == 0): no
// per-lane array (llvmpipe keeps a dynamically indexed one in scratch memory, loaded and stored
// lane by lane); the head is read three times as vec4s (sum, centred variance, then normalise +
// rotate + store), all from L1. Indices into qkv, the norms and the table then count vec4s.
layout(local_size_x_id = 0) in;

#ifdef VEC4
layout(std430, binding = 0) buffer QKV { vec4 qkv[]; };
layout(std430, binding = 1) readonly buffer QN { vec4 qn[]; };
layout(std430, binding = 2) readonly buffer KN { vec4 kn[]; };
layout(std430, binding = 3) readonly buffer Rope { vec4 rope[]; };
#else
layout(std430, binding = 0) buffer QKV { float qkv[]; };
layout(std430, binding = 1) readonly buffer QN { float qn[]; };
layout(std430, binding = 2) readonly buffer KN { float kn[]; };
layout(std430, binding = 3) readonly buffer Rope { float rope[]; };
#endif

layout(push_constant) uniform Push {
  uint tokens;
  uint tokens_per_frame;
  uint patch_start;
  uint grid_w;
  uint heads;
  uint head_dim;
  uint max_pos;
  float eps;
  uint flags;
  uint qkv_first;
  uint token0;
} pc;

const uint MAX_D = 256;

// The RoPE position (y, x) of token t of this chunk: (0, 0) for the special tokens.
uvec2 rope_position(uint t) {
  const uint tl = (pc.token0 + t) % pc.tokens_per_frame;
  if (tl < pc.patch_start) return uvec2(0u);
  const uint p = tl - pc.patch_start;
  return uvec2(p / pc.grid_w + 1u, p % pc.grid_w + 1u);
}

#ifdef VEC4
void main() {
  const uint id = gl_GlobalInvocationID.x;
  if (id >= pc.tokens * pc.heads * 2u) return;
  const uint which = id % 2u;  // 0 = q, 1 = k
  const uint h = (id / 2u) % pc.heads;
  const uint t = id / (2u * pc.heads);
  const uint d4 = pc.head_dim / 4u;  // vec4s per head
  const uint C4 = pc.heads * d4;
  const uint base = pc.qkv_first + t * 3u * C4 + which * C4 + h * d4;
  const bool norm = (pc.flags & 1u) != 0u;

  float mean = 0.0, rstd = 1.0;
  if (norm) {
    vec4 s4 = vec4(0.0);
    for (uint i = 0; i < d4; ++i) s4 += qkv[base + i];
    mean = ((s4.x + s4.y) + (s4.z + s4.w)) / float(pc.head_dim);
    vec4 v4 = vec4(0.0);
    for (uint i = 0; i < d4; ++i) {
      const vec4 e = qkv[base + i] - mean;
      v4 += e * e;
    }
    rstd = inversesqrt(((v4.x + v4.y) + (v4.z + v4.w)) / float(pc.head_dim) + pc.eps);
  }
  // Normalised vec4 i of the head (weight then bias in the norm's [2d]).
#define NORMED(i) (norm ? (qkv[base + (i)] - mean) * rstd * (which == 0u ? qn[i] : kn[i]) + \
                          (which == 0u ? qn[d4 + (i)] : kn[d4 + (i)]) : qkv[base + (i)])
  if ((pc.flags & 2u) == 0u) {
    for (uint i = 0; i < d4; ++i) qkv[base + i] = NORMED(i);
    return;
  }
  const uvec2 pos = rope_position(t);
  const uint half4 = d4 / 2u, quarter4 = d4 / 4u;
  const uint sin_off = pc.max_pos * half4;
  for (uint part = 0; part < 2u; ++part) {
    const uint row = (part == 0u ? pos.x : pos.y) * half4;  // table row of this half's position
    const uint o = part * half4;
    for (uint j = 0; j < quarter4; ++j) {
      // Channels j and j + quarter of this half share the angle (cat(angles, angles)).
      const vec4 c1 = rope[row + j], s1 = rope[sin_off + row + j];
      const vec4 c2 = rope[row + j + quarter4], s2 = rope[sin_off + row + j + quarter4];
      const vec4 x1 = NORMED(o + j), x2 = NORMED(o + j + quarter4);
      qkv[base + o + j] = x1 * c1 - x2 * s1;
      qkv[base + o + j + quarter4] = x2 * c2 + x1 * s2;
    }
  }
#undef NORMED
}
#else
void main() {
  const uint id = gl_GlobalInvocationID.x;
  if (id >= pc.tokens * pc.heads * 2u) return;
  const uint which = id % 2u;  // 0 = q, 1 = k
  const uint h = (id / 2u) % pc.heads;
  const uint t = id / (2u * pc.heads);
  const uint d = pc.head_dim;
  const uint C = pc.heads * d;
  const uint base = pc.qkv_first + t * 3u * C + which * C + h * d;

  float v[MAX_D];
  for (uint i = 0; i < d; ++i) v[i] = qkv[base + i];

  if ((pc.flags & 1u) != 0u) {
    float mean = 0.0;
    for (uint i = 0; i < d; ++i) mean += v[i];
    mean /= float(d);
    float var = 0.0;
    for (uint i = 0; i < d; ++i) var += (v[i] - mean) * (v[i] - mean);
    const float rstd = inversesqrt(var / float(d) + pc.eps);
    for (uint i = 0; i < d; ++i) {
      const float w = which == 0u ? qn[i] : kn[i];
      const float b = which == 0u ? qn[d + i] : kn[d + i];
      v[i] = (v[i] - mean) * rstd * w + b;
    }
  }

  if ((pc.flags & 2u) != 0u) {
    const uvec2 yx = rope_position(t);
    const uint py = yx.x, px = yx.y;
    const uint half_d = d / 2u, quarter = d / 4u;
    const uint sin_off = pc.max_pos * half_d;
    for (uint part = 0; part < 2u; ++part) {
      const uint pos = part == 0u ? py : px;
      const uint o = part * half_d;
      for (uint j = 0; j < quarter; ++j) {
        // Channels j and j + quarter of this half share the angle (cat(angles, angles)).
        const float c1 = rope[pos * half_d + j], s1 = rope[sin_off + pos * half_d + j];
        const float c2 = rope[pos * half_d + j + quarter], s2 = rope[sin_off + pos * half_d + j + quarter];
        const float x1 = v[o + j], x2 = v[o + j + quarter];
        v[o + j] = x1 * c1 - x2 * s1;
        v[o + j + quarter] = x2 * c2 + x1 * s2;
      }
    }
  }

  for (uint i = 0; i < d; ++i) qkv[base + i] = v[i];
}
#endif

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
layout(local_size_x_id = 0) in;

layout(std430, binding = 0) buffer QKV { float qkv[]; };
layout(std430, binding = 1) readonly buffer QN { float qn[]; };
layout(std430, binding = 2) readonly buffer KN { float kn[]; };
layout(std430, binding = 3) readonly buffer Rope { float rope[]; };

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
    const uint tl = (pc.token0 + t) % pc.tokens_per_frame;
    uint py = 0u, px = 0u;
    if (tl >= pc.patch_start) {
      const uint p = tl - pc.patch_start;
      py = p / pc.grid_w + 1u;
      px = p % pc.grid_w + 1u;
    }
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

#version 450
// Row LayerNorm:  y = (x - mean) / sqrt(var + eps) * weight + bias  over the last dim C.
// Reproduces: torch.nn.LayerNorm(C, eps) (biased variance, as PyTorch); `affine`
// = 0 gives elementwise_affine=False.
//
// Bindings:   0 x [rows, C] fp32   1 weight [C]   2 bias [C]   3 y [rows, C] (may alias x)
// Push:       LayerNormPush { uint rows; uint C; float eps; uint affine; uint x_first; uint y_first; }
//             (one dispatch per chunk of rows, ops/row_chunks.h: *_first = float index of its first row)
// Spec:       0 local_size_x (= subgroup size: one subgroup per row, no shared memory)
// Dispatch:   x = min(rows, maxComputeWorkGroupCount.x); workgroups loop over rows.
// Two passes over the row (mean, then centred variance) as torch does for accuracy.
#extension GL_KHR_shader_subgroup_arithmetic : require
#extension GL_EXT_samplerless_texture_functions : require  // textureBuffer (samplerBuffer: invalid in SPIR-V 1.6)
#extension GL_GOOGLE_include_directive : require
#include "common/operand_reads.glsl"

layout(local_size_x_id = 0) in;

#ifdef VEC4
// C % 4 == 0 and rows on whole vec4s: x, weight, bias read as RGBA32F texels (storage vec4s with
// STORAGE_READS), y written as vec4s; C, x_first, y_first then count vec4s. On llvmpipe every
// storage access loops over the lanes: 4 floats per access instead of 1.
DECLARE_F32_INPUT(0, X)
DECLARE_F32_INPUT(1, W)
DECLARE_F32_INPUT(2, Bi)
layout(std430, binding = 3) writeonly buffer Y { vec4 y[]; };
#define VALUE vec4
#define LOAD_X(i) X_at4(i)
#define LOAD_W(i) W_at4(i)
#define LOAD_B(i) Bi_at4(i)
#define ELEMENTS(c) (4u * (c))
float hsum(vec4 v) { return (v.x + v.y) + (v.z + v.w); }
#else
layout(std430, binding = 0) readonly buffer X { float x[]; };
layout(std430, binding = 1) readonly buffer W { float w[]; };
layout(std430, binding = 2) readonly buffer Bi { float bias[]; };
layout(std430, binding = 3) writeonly buffer Y { float y[]; };
#define VALUE float
#define LOAD_X(i) x[i]
#define LOAD_W(i) w[i]
#define LOAD_B(i) bias[i]
#define ELEMENTS(c) (c)
float hsum(float v) { return v; }
#endif

layout(push_constant) uniform Push {
  uint rows;
  uint C;
  float eps;
  uint affine;
  uint x_first;
  uint y_first;
} pc;

void main() {
  const uint lane = gl_SubgroupInvocationID;
  const uint lanes = gl_SubgroupSize;
  const float n = float(ELEMENTS(pc.C));  // pc.C counts vec4s with VEC4
  for (uint row = gl_WorkGroupID.x; row < pc.rows; row += gl_NumWorkGroups.x) {
    const uint base = pc.x_first + row * pc.C, ybase = pc.y_first + row * pc.C;
    VALUE s = VALUE(0.0);
    for (uint c = lane; c < pc.C; c += lanes) s += LOAD_X(base + c);
    const float mean = subgroupAdd(hsum(s)) / n;
    VALUE v = VALUE(0.0);
    for (uint c = lane; c < pc.C; c += lanes) {
      const VALUE d = LOAD_X(base + c) - mean;
      v += d * d;
    }
    const float rstd = inversesqrt(subgroupAdd(hsum(v)) / n + pc.eps);
    for (uint c = lane; c < pc.C; c += lanes) {
      const VALUE t = (LOAD_X(base + c) - mean) * rstd;
      y[ybase + c] = pc.affine != 0u ? t * LOAD_W(c) + LOAD_B(c) : t;
    }
  }
}

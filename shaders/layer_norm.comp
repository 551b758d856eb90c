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

layout(local_size_x_id = 0) in;

layout(std430, binding = 0) readonly buffer X { float x[]; };
layout(std430, binding = 1) readonly buffer W { float w[]; };
layout(std430, binding = 2) readonly buffer Bi { float bias[]; };
layout(std430, binding = 3) writeonly buffer Y { float y[]; };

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
  for (uint row = gl_WorkGroupID.x; row < pc.rows; row += gl_NumWorkGroups.x) {
    const uint base = pc.x_first + row * pc.C, ybase = pc.y_first + row * pc.C;
    float s = 0.0;
    for (uint c = lane; c < pc.C; c += lanes) s += x[base + c];
    const float mean = subgroupAdd(s) / float(pc.C);
    float v = 0.0;
    for (uint c = lane; c < pc.C; c += lanes) {
      float d = x[base + c] - mean;
      v += d * d;
    }
    const float rstd = inversesqrt(subgroupAdd(v) / float(pc.C) + pc.eps);
    for (uint c = lane; c < pc.C; c += lanes) {
      float t = (x[base + c] - mean) * rstd;
      y[ybase + c] = pc.affine != 0u ? t * w[c] + bias[c] : t;
    }
  }
}

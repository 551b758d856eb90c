#version 450
// Row softmax in fp32:  y[r, :] = softmax(x[r, :] * scale).
// Reproduces: torch.softmax(x * scale, dim=-1) (max-subtracted, fp32).
//
// Bindings:   0 x [rows, C] fp32   1 y [rows, C] fp32 (may alias x)
// Push:       SoftmaxPush { uint rows; uint C; float scale; uint x_first; uint y_first; }
//             (one dispatch per chunk of rows, ops/row_chunks.h: *_first = float index of its first row)
// Spec:       0 local_size_x (= subgroup size: one subgroup per row)
// Dispatch:   x = min(rows, maxComputeWorkGroupCount.x); workgroups loop over rows.
#extension GL_KHR_shader_subgroup_arithmetic : require

layout(local_size_x_id = 0) in;

layout(std430, binding = 0) readonly buffer X { float x[]; };
layout(std430, binding = 1) writeonly buffer Y { float y[]; };

layout(push_constant) uniform Push {
  uint rows;
  uint C;
  float scale;
  uint x_first;
  uint y_first;
} pc;

void main() {
  const uint lane = gl_SubgroupInvocationID;
  const uint lanes = gl_SubgroupSize;
  for (uint row = gl_WorkGroupID.x; row < pc.rows; row += gl_NumWorkGroups.x) {
    const uint base = pc.x_first + row * pc.C, ybase = pc.y_first + row * pc.C;
    float m = -3.402823466e38;
    for (uint c = lane; c < pc.C; c += lanes) m = max(m, x[base + c] * pc.scale);
    m = subgroupMax(m);
    float s = 0.0;
    for (uint c = lane; c < pc.C; c += lanes) s += exp(x[base + c] * pc.scale - m);
    const float inv = 1.0 / subgroupAdd(s);
    for (uint c = lane; c < pc.C; c += lanes) y[ybase + c] = exp(x[base + c] * pc.scale - m) * inv;
  }
}

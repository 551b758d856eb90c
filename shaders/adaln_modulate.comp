#version 450
// adaLN-style modulation of the camera head:
//   y = gate * (LayerNorm_noaffine(x) * (1 + scale) + shift) + x
// where [shift, scale, gate] = mod[row, 0:C], mod[row, C:2C], mod[row, 2C:3C].
// Reproduces: CameraHead.trunk_fn's gate_msa * modulate(adaln_norm(pose_tokens), shift_msa,
// scale_msa) + pose_tokens, with modulate(x, shift, scale) = x * (1 + scale) + shift.
//
// Bindings:   0 x [rows, C]   1 mod [rows, 3C]   2 y [rows, C]
// Push:       AdalnPush { uint rows; uint C; float eps; uint x_first, mod_first, y_first; } (a chunk of rows,
//             ops/row_chunks.h: the float index of its first row in each binding)
// Spec:       0 local_size_x (= subgroup size: one subgroup per row)
// Dispatch:   x = min(rows, maxComputeWorkGroupCount.x)
#extension GL_KHR_shader_subgroup_arithmetic : require

layout(local_size_x_id = 0) in;

layout(std430, binding = 0) readonly buffer X { float x[]; };
layout(std430, binding = 1) readonly buffer M { float mod_[]; };
layout(std430, binding = 2) writeonly buffer Y { float y[]; };

layout(push_constant) uniform Push {
  uint rows;
  uint C;
  float eps;
  uint x_first;
  uint mod_first;
  uint y_first;
} pc;

void main() {
  const uint lane = gl_SubgroupInvocationID, lanes = gl_SubgroupSize;
  for (uint row = gl_WorkGroupID.x; row < pc.rows; row += gl_NumWorkGroups.x) {
    const uint base = pc.x_first + row * pc.C, mb = pc.mod_first + row * 3u * pc.C, yb = pc.y_first + row * pc.C;
    float s = 0.0;
    for (uint c = lane; c < pc.C; c += lanes) s += x[base + c];
    const float mean = subgroupAdd(s) / float(pc.C);
    float v = 0.0;
    for (uint c = lane; c < pc.C; c += lanes) v += (x[base + c] - mean) * (x[base + c] - mean);
    const float rstd = inversesqrt(subgroupAdd(v) / float(pc.C) + pc.eps);
    for (uint c = lane; c < pc.C; c += lanes) {
      const float xn = (x[base + c] - mean) * rstd;
      const float shift = mod_[mb + c], scale = mod_[mb + pc.C + c], gate = mod_[mb + 2u * pc.C + c];
      y[yb + c] = gate * (xn * (1.0 + scale) + shift) + x[base + c];
    }
  }
}

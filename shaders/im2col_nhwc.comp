#version 450
// im2col for Conv2d on NHWC tensors (zero padding, any kernel/stride):
//   col[r, (ky*KW + kx)*C + c] = x[f, oy*stride - pad + ky, ox*stride - pad + kx, c]   (0 outside)
// for output pixels r = row_first + i, (f, oy, ox) = unravel(r, [F, OH, OW]). With the
// weight permuted to [OC, KH, KW, C], Conv2d == linear(col, weight) in NHWC.
// Reproduces: the unfold inside torch.nn.Conv2d (the DPT heads' 3×3 / stride-2 convs).
//
// Bindings:   0 x [F, H, W, C] fp32 texels (R32F: reads past maxStorageBufferRange)   1 col [rows, KH*KW*C] fp32
// Push:       Im2colPush { uint rows; uint row_first; uint H; uint W; uint C; uint OH; uint OW;
//             uint KH; uint KW; uint stride; uint pad; }
// Spec:       0 local_size_x
// Dispatch:   x = ceil(rows*KH*KW*C / local_size_x), grid-stride loop.
layout(local_size_x_id = 0) in;

layout(binding = 0) uniform samplerBuffer X;
layout(std430, binding = 1) writeonly buffer Col { float col[]; };

layout(push_constant) uniform Push {
  uint rows;
  uint row_first;
  uint H, W, C;
  uint OH, OW;
  uint KH, KW;
  uint stride;
  uint pad;
} pc;

void main() {
  const uint K = pc.KH * pc.KW * pc.C;
  const uint total = pc.rows * K;
  const uint step = gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  for (uint i = gl_GlobalInvocationID.x; i < total; i += step) {
    const uint k = i % K;
    const uint r = pc.row_first + i / K;
    const uint c = k % pc.C;
    const uint kx = (k / pc.C) % pc.KW;
    const uint ky = k / (pc.C * pc.KW);
    const uint ox = r % pc.OW;
    const uint oy = (r / pc.OW) % pc.OH;
    const uint f = r / (pc.OW * pc.OH);
    const int iy = int(oy * pc.stride + ky) - int(pc.pad);
    const int ix = int(ox * pc.stride + kx) - int(pc.pad);
    float v = 0.0;
    if (iy >= 0 && ix >= 0 && iy < int(pc.H) && ix < int(pc.W))
      v = texelFetch(X, int(((f * pc.H + uint(iy)) * pc.W + uint(ix)) * pc.C + c)).x;
    col[i] = v;
  }
}

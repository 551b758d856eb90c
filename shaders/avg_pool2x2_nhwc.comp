#version 450
// 2×2 average pooling, stride 2, of NHWC feature maps (odd sizes floor, as F.avg_pool2d).
// Reproduces: CorrBlock's pyramid, F.avg_pool2d(fmaps, kernel_size=2, stride=2), on NHWC data.
//
// Bindings:   0 x [F, IH, IW, C] fp32   1 y [F, IH/2, IW/2, C] fp32
// Push:       AvgPoolPush { uint F; uint IH; uint IW; uint C; uint x_first; uint y_first; } (one dispatch per
//             chunk of frames, ops/row_chunks.h: *_first = float index of its first frame in each binding)
// Spec:       0 local_size_x
// Dispatch:   x = ceil(numel(y) / local_size_x), grid-stride loop.
layout(local_size_x_id = 0) in;

layout(std430, binding = 0) readonly buffer X { float x[]; };
layout(std430, binding = 1) writeonly buffer Y { float y[]; };

layout(push_constant) uniform Push {
  uint F, IH, IW, C;
  uint x_first, y_first;
} pc;

void main() {
  const uint OH = pc.IH / 2u, OW = pc.IW / 2u;
  const uint total = pc.F * OH * OW * pc.C;
  const uint step = gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  for (uint i = gl_GlobalInvocationID.x; i < total; i += step) {
    const uint c = i % pc.C;
    const uint ox = (i / pc.C) % OW;
    const uint oy = (i / (pc.C * OW)) % OH;
    const uint f = i / (pc.C * OW * OH);
    const uint row0 = (f * pc.IH + 2u * oy) * pc.IW + 2u * ox, row1 = row0 + pc.IW, xb = pc.x_first;
    // torch sums the window row by row, then divides by the window size.
    const float s = ((x[xb + row0 * pc.C + c] + x[xb + (row0 + 1u) * pc.C + c]) + x[xb + row1 * pc.C + c]) +
                    x[xb + (row1 + 1u) * pc.C + c];
    y[pc.y_first + i] = s / 4.0;
  }
}

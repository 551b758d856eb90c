#version 450
// Scatter of a ConvTranspose2d with kernel == stride (no overlap) computed as a GEMM:
//   out[f, y*k + ky, x*k + kx, oc] = in[(f*h + y)*w + x, (ky*k + kx)*OC + oc]
// Reproduces: torch.nn.ConvTranspose2d(C, OC, kernel_size=k, stride=k) (DPT resize_layers 0, 1)
// together with linear(x, weight permuted to [(ky, kx, oc), C]).
//
// Bindings:   0 in [F*h*w, k*k*OC] fp32   1 out [F, h*k, w*k, OC] fp32
// Push:       PixelShufflePush { uint F; uint h; uint w; uint k; uint OC; uint dst_first; } (one dispatch per
//             chunk of frames, ops/row_chunks.h: dst_first = float index of its first frame in binding 1)
// Spec:       0 local_size_x
// Dispatch:   x = ceil(F*h*w*k*k / local_size_x), grid-stride loop over segments: one invocation
//             moves the OC contiguous values of one (input pixel, ky, kx), which are contiguous in
//             `in` too (segment s starts at s*OC).
// Why segments: lavapipe has no vector integer division, and a per-element unravel (8 div/mods)
// cost more than the copy (0.33 GB/s in the 1B profile). VEC4 (OC % 4 == 0, dst_first % 4 == 0):
// the segment moves as vec4s; OC and dst_first then count vec4s.
layout(local_size_x_id = 0) in;

#ifdef VEC4
#define VALUE vec4
#else
#define VALUE float
#endif
layout(std430, binding = 0) readonly buffer In { VALUE src[]; };
layout(std430, binding = 1) writeonly buffer Out { VALUE dst[]; };

layout(push_constant) uniform Push {
  uint F, h, w, k, OC;
  uint dst_first;
} pc;

void main() {
  const uint taps = pc.k * pc.k, OW = pc.w * pc.k, OH = pc.h * pc.k;
  const uint segments = pc.F * pc.h * pc.w * taps;
  const uint step = gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  for (uint seg = gl_GlobalInvocationID.x; seg < segments; seg += step) {
    const uint pix = seg / taps, tap = seg % taps;
    const uint ky = tap / pc.k, kx = tap % pc.k;
    const uint x = pix % pc.w, y = (pix / pc.w) % pc.h, f = pix / (pc.w * pc.h);
    const uint out0 = pc.dst_first + ((f * OH + y * pc.k + ky) * OW + x * pc.k + kx) * pc.OC;
    const uint in0 = seg * pc.OC;
    for (uint c = 0u; c < pc.OC; ++c) dst[out0 + c] = src[in0 + c];
  }
}

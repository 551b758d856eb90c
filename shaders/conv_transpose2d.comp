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
// Dispatch:   x = ceil(F*h*k*w*k*OC / local_size_x), grid-stride loop over outputs.
layout(local_size_x_id = 0) in;

layout(std430, binding = 0) readonly buffer In { float src[]; };
layout(std430, binding = 1) writeonly buffer Out { float dst[]; };

layout(push_constant) uniform Push {
  uint F, h, w, k, OC;
  uint dst_first;
} pc;

void main() {
  const uint OW = pc.w * pc.k, OH = pc.h * pc.k;
  const uint total = pc.F * OH * OW * pc.OC;
  const uint step = gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  for (uint i = gl_GlobalInvocationID.x; i < total; i += step) {
    const uint oc = i % pc.OC;
    const uint X = (i / pc.OC) % OW;
    const uint Y = (i / (pc.OC * OW)) % OH;
    const uint f = i / (pc.OC * OW * OH);
    const uint y = Y / pc.k, ky = Y % pc.k, x = X / pc.k, kx = X % pc.k;
    dst[pc.dst_first + i] = src[((f * pc.h + y) * pc.w + x) * (pc.k * pc.k * pc.OC) + (ky * pc.k + kx) * pc.OC + oc];
  }
}

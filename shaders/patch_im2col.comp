#version 450
// ImageNet normalisation + im2col for a stride = kernel conv (the 14×14/14 patch embed):
//   col[f*P + p, c*ps*ps + ky*ps + kx] = (img[f, c, py*ps + ky, px*ps + kx] - mean[c]) / std[c]
// so that Conv2d(3, C, ps, stride=ps)(normalised images) == linear(col, weight.view(C, 3*ps*ps)).
// Reproduces: Aggregator's (images - _resnet_mean) / _resnet_std, then PatchEmbed.proj's unfold.
//
// Bindings:   0 images [frames, 3, H, W] fp32   1 col [frames * gh * gw, 3*ps*ps] fp32
// Push:       PatchIm2colPush { uint frames; uint H; uint W; uint ps; uint gh; uint gw; uint img_first; uint col_first;
//             vec4 mean; vec4 inv_std; } (one dispatch per chunk of frames, ops/row_chunks.h; *_first: float
//             index of the chunk's first frame in each binding)
// Spec:       0 local_size_x
// Dispatch:   x = ceil(frames*gh*gw*3*ps*ps / local_size_x), grid-stride loop.
layout(local_size_x_id = 0) in;

layout(std430, binding = 0) readonly buffer Img { float img[]; };
layout(std430, binding = 1) writeonly buffer Col { float col[]; };

layout(push_constant) uniform Push {
  uint frames;
  uint H;
  uint W;
  uint ps;
  uint gh;
  uint gw;
  uint img_first;
  uint col_first;
  vec4 mean;
  vec4 inv_std;
} pc;

void main() {
  const uint K = 3u * pc.ps * pc.ps;
  const uint total = pc.frames * pc.gh * pc.gw * K;
  const uint stride = gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  for (uint i = gl_GlobalInvocationID.x; i < total; i += stride) {
    const uint k = i % K;
    const uint row = i / K;
    const uint p = row % (pc.gh * pc.gw);
    const uint f = row / (pc.gh * pc.gw);
    const uint c = k / (pc.ps * pc.ps);
    const uint ky = (k / pc.ps) % pc.ps;
    const uint kx = k % pc.ps;
    const uint y = (p / pc.gw) * pc.ps + ky;
    const uint x = (p % pc.gw) * pc.ps + kx;
    const float v = img[pc.img_first + ((f * 3u + c) * pc.H + y) * pc.W + x];
    col[pc.col_first + i] = (v - pc.mean[c]) * pc.inv_std[c];
  }
}

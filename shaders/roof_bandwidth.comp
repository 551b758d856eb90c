#version 450
// Roofline microbenchmark: the device's streaming memory bandwidth (`vggt-edge profile`'s
// memory roof). Each workgroup streams one contiguous block of `per_group` vec4s, its lanes
// interleaved inside the block (coalesced on GPUs; one sequential stream per CPU thread on
// llvmpipe). MODE 0 copies src to dst (bytes = 2·16·n4); MODE 1 only reads src and writes one
// vec4 sum per invocation (bytes ≈ 16·n4) so the loads cannot be removed. The TEXEL variant
// reads src through a uniform texel buffer (faster than storage buffers on llvmpipe).
// Buffers must be much larger than the last-level cache; the host sizes them.
// Reproduces: nothing in PyTorch; a measurement, not an op.
//
// Bindings:   0 src [n4] vec4 (read; storage buffer, or RGBA32F uniform texel buffer with TEXEL)
//             1 dst (write): [n4] vec4 for MODE 0, [groups·local_size_x] vec4 for MODE 1
// Push:       RoofBandwidthPush { uint n4; uint per_group; }  vec4s in all, vec4s per workgroup
// Spec:       0 local_size_x, 1 MODE (0 copy, 1 read)
// Dispatch:   x = ceil(n4 / per_group) ≤ maxComputeWorkGroupCount.x
#extension GL_EXT_samplerless_texture_functions : require  // textureBuffer (samplerBuffer: invalid in SPIR-V 1.6)
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint MODE = 0;

#ifdef TEXEL
layout(binding = 0) uniform textureBuffer src_texels;
vec4 load_src(uint i) { return texelFetch(src_texels, int(i)); }
#else
layout(std430, binding = 0) readonly buffer Src { vec4 src[]; };
vec4 load_src(uint i) { return src[i]; }
#endif
layout(std430, binding = 1) writeonly buffer Dst { vec4 dst[]; };

layout(push_constant) uniform Push {
  uint n4;
  uint per_group;
} pc;

void main() {
  const uint L = gl_WorkGroupSize.x;
  const uint begin = gl_WorkGroupID.x * pc.per_group;
  const uint end = min(begin + pc.per_group, pc.n4);
  uint i = begin + gl_LocalInvocationID.x;
  if (MODE == 0) {
    for (; i < end; i += L) dst[i] = load_src(i);
    return;
  }
  // Four independent sums: the adds are not one serial dependency chain.
  vec4 s0 = vec4(0.0), s1 = vec4(0.0), s2 = vec4(0.0), s3 = vec4(0.0);
  for (; i + 3 * L < end; i += 4 * L) {
    s0 += load_src(i);
    s1 += load_src(i + L);
    s2 += load_src(i + 2 * L);
    s3 += load_src(i + 3 * L);
  }
  for (; i < end; i += L) s0 += load_src(i);
  dst[gl_GlobalInvocationID.x] = (s0 + s1) + (s2 + s3);
}

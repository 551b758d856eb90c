#version 450
// Roofline microbenchmark: the device's peak fp32 FMA throughput (`vggt-edge profile`'s
// compute roof). Every invocation runs CHAINS independent vec4 chains acc = acc·a + b,
// UNROLL steps per loop trip: register-resident, no memory traffic inside the loop, enough
// independent chains to cover the FMA latency. The host runs it in two geometries and keeps
// the faster: one subgroup per workgroup (llvmpipe: a workgroup is one CPU thread, its 8
// lanes one SIMD register) and 256-invocation workgroups (GPUs: many warps per core).
// a ≈ 1 - ε and b = ε keep the values near 1: no overflow, no denormal slow paths.
// Reproduces: nothing in PyTorch; a measurement, not an op.
//
// Bindings:   0 result [groups·local_size_x] vec4 (write): each invocation's sum, so the
//               compiler cannot remove the chains
// Push:       RoofFmaPush { uint iters; float a; float b; }
// Spec:       0 local_size_x, 1 CHAINS (independent vec4 accumulators, 1..16)
// Dispatch:   x = any number of workgroups ≤ maxComputeWorkGroupCount.x;
//             FLOPs = groups · local_size_x · CHAINS · 4 components · UNROLL · 2 · iters
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint CHAINS = 8;

layout(std430, binding = 0) writeonly buffer Result { vec4 result[]; };

layout(push_constant) uniform Push {
  uint iters;
  float a;
  float b;
} pc;

const uint UNROLL = 4;  // mirrored by kRoofFmaUnroll in src/profile/roofline.cpp

void main() {
  const vec4 a = vec4(pc.a);
  const vec4 b = vec4(pc.b);
  vec4 acc[CHAINS];
  for (uint c = 0; c < CHAINS; ++c) acc[c] = vec4(float(gl_LocalInvocationID.x + c)) * 1e-3 + vec4(0.0, 0.25, 0.5, 0.75);
  for (uint i = 0; i < pc.iters; ++i) {
    for (uint c = 0; c < CHAINS; ++c) acc[c] = fma(acc[c], a, b);
    for (uint c = 0; c < CHAINS; ++c) acc[c] = fma(acc[c], a, b);
    for (uint c = 0; c < CHAINS; ++c) acc[c] = fma(acc[c], a, b);
    for (uint c = 0; c < CHAINS; ++c) acc[c] = fma(acc[c], a, b);
  }
  vec4 sum = vec4(0.0);
  for (uint c = 0; c < CHAINS; ++c) sum += acc[c];
  result[gl_GlobalInvocationID.x] = sum;
}

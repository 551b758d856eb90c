#version 450
// Linear layer in the nn.Linear layout:  Y[M,N] = X[M,K] · W[N,K]ᵀ (+ bias[N]) (then GELU).
// The first llvmpipe design ("ksplit"), kept for comparisons (VGGT_EDGE_GEMM_KERNEL=ksplit);
// gemm_rotate.comp replaced it as the CPU-device kernel.
// Reproduces: torch.nn.functional.linear(x, weight, bias) (+ nn.GELU() or nn.ReLU()).
//
// CPU-style register blocking for llvmpipe (see LAVAPIPE_NOTES): a workgroup is
// one subgroup; it owns a TM×TN output tile. The subgroup's lanes split K (lane l
// takes K-chunks l, l+S, ...), each lane keeps TM×TN partial sums in registers and
// a subgroupAdd reduces them at the end. Operands are read through uniform texel
// buffers (gathers, the fast read path on llvmpipe): vec4 texels (RGBA32F) when
// K % 4 == 0 (VEC4 variant), scalar texels (R32F) otherwise. No shared memory.
// Rows and columns past M/N are clamped on read and skipped on write.
//
// Bindings:   0 X texels [M*K]   1 W texels [N*K]   2 bias [N] fp32 storage   3 Y [M, ldy] fp32 storage
// Push:       GemmPush (src/ops/gemm.h); this kernel reads M, N, K, ldy and flags bits 0 (bias),
//             4 (GELU) and 5 (ReLU)
// Spec:       0 local_size_x (= subgroup size S), 1 TM, 2 TN
// Dispatch:   x = ceil(N / TN), y = ceil(M / TM).
#extension GL_EXT_samplerless_texture_functions : require  // textureBuffer (samplerBuffer: invalid in SPIR-V 1.6)
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#include "common/activations.glsl"

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint TM = 4;
layout(constant_id = 2) const uint TN = 4;

layout(binding = 0) uniform textureBuffer Xt;
layout(binding = 1) uniform textureBuffer Wt;
layout(std430, binding = 2) readonly buffer Bias { float bias[]; };
layout(std430, binding = 3) writeonly buffer Y { float y[]; };

layout(push_constant) uniform Push {
  uint M;
  uint N;
  uint K;
  uint ldy;
  uint ldr;         // (unused here: GemmPush is shared with gemm_rotate/gemm_tiled)
  uint w_words;
  uint groups;
  uint group_size;
  uint flags;       // 1: bias
} pc;

#ifdef VEC4
#define VEC vec4
#define FETCH(t, i) texelFetch(t, int(i))
#define CHUNKS (pc.K / 4u)
#else
#define VEC float
#define FETCH(t, i) texelFetch(t, int(i)).x
#define CHUNKS pc.K
#endif

void main() {
  const uint lane = gl_SubgroupInvocationID;
  const uint S = gl_SubgroupSize;
  const uint m0 = gl_WorkGroupID.y * TM;
  const uint n0 = gl_WorkGroupID.x * TN;
  const uint kc = CHUNKS;

  uint xrow[TM];
  for (uint r = 0; r < TM; ++r) xrow[r] = min(m0 + r, pc.M - 1u) * kc;
  uint wrow[TN];
  for (uint c = 0; c < TN; ++c) wrow[c] = min(n0 + c, pc.N - 1u) * kc;

  float acc[TM][TN];
  for (uint r = 0; r < TM; ++r)
    for (uint c = 0; c < TN; ++c) acc[r][c] = 0.0;

  for (uint k = lane; k < kc; k += S) {
    VEC xv[TM];
    for (uint r = 0; r < TM; ++r) xv[r] = FETCH(Xt, xrow[r] + k);
    for (uint c = 0; c < TN; ++c) {
      VEC wv = FETCH(Wt, wrow[c] + k);
      for (uint r = 0; r < TM; ++r) {
#ifdef VEC4
        acc[r][c] += dot(xv[r], wv);
#else
        acc[r][c] = fma(xv[r], wv, acc[r][c]);
#endif
      }
    }
  }

  for (uint r = 0; r < TM; ++r) {
    for (uint c = 0; c < TN; ++c) {
      float s = subgroupAdd(acc[r][c]);
      const uint m = m0 + r, n = n0 + c;
      if (lane == 0u && m < pc.M && n < pc.N) {
        if ((pc.flags & 1u) != 0u) s += bias[n];
        if ((pc.flags & 16u) != 0u) s = vge_gelu(s);
        if ((pc.flags & 32u) != 0u) s = max(s, 0.0);
        y[m * pc.ldy + n] = s;
      }
    }
  }
}

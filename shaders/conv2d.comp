#version 450
// im2col for Conv2d on NHWC tensors (zero padding, any kernel/stride):
//   col[r, (ky*KW + kx)*C + c] = x[f, oy*stride - pad_top + ky, ox*stride - pad + kx, c]   (0 outside)
// for output pixels r = row_first + i, (f, oy, ox) = unravel(r, [F, OH, OW]); pad_top = pad except for a
// band of a frame's rows (a frame larger than one binding), whose rows above are not padding. With the
// weight permuted to [OC, KH, KW, C], Conv2d == linear(col, weight) in NHWC.
// Reproduces: the unfold inside torch.nn.Conv2d (the DPT heads' 3×3 / stride-2 convs).
//
// Bindings:   0 x [F, H, W, C] fp32 texels (R32F, RGBA32F with VEC4: reads past maxStorageBufferRange; storage
//             with STORAGE_READS)   1 col [rows, KH*KW*C] fp32
// Push:       Im2colPush { uint rows; uint row_first; uint H; uint W; uint C; uint OH; uint OW;
//             uint KH; uint KW; uint stride; uint pad; uint pad_top; uint x_first; }
//             x_first: x's first element inside its binding (vec4s with VEC4), the aligned offset's slack
// Spec:       0 local_size_x
// Dispatch:   x = ceil(rows*KH*KW / local_size_x), grid-stride loop; one invocation copies the C
//             contiguous channels of one (pixel, ky, kx) segment.
// VEC4 (C % 4 == 0, every model conv): the segment moves as C/4 vec4s, x read as RGBA32F texels
// (C/4 fetches instead of C) and col written as vec4s: 2.5-3x the bandwidth of the float copy.
// Why segments: lavapipe runs invocations as SIMD lanes and has no vector integer division, so the
// seven div/mods of a per-element unravel cost more than the copy itself (0.16 GB/s measured in the
// 1B profile); per segment they are paid once for C values.
#extension GL_EXT_samplerless_texture_functions : require  // textureBuffer (samplerBuffer: invalid in SPIR-V 1.6)
#extension GL_GOOGLE_include_directive : require
#include "common/operand_reads.glsl"
layout(local_size_x_id = 0) in;

DECLARE_F32_INPUT(0, X)  // texels, or storage with STORAGE_READS
#ifdef VEC4
layout(std430, binding = 1) writeonly buffer Col { vec4 col[]; };  // indices in vec4s
#define SEG_LEN (pc.C / 4u)
#define SEG_READ(i) X_at4(i)
#define ZERO vec4(0.0)
#else
layout(std430, binding = 1) writeonly buffer Col { float col[]; };
#define SEG_LEN pc.C
#define SEG_READ(i) X_at(i)
#define ZERO 0.0
#endif

layout(push_constant) uniform Push {
  uint rows;
  uint row_first;
  uint H, W, C;
  uint OH, OW;
  uint KH, KW;
  uint stride;
  uint pad;
  uint pad_top;
  uint x_first;
} pc;

void main() {
  const uint taps = pc.KH * pc.KW;
  const uint segments = pc.rows * taps;
  const uint step = gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  for (uint seg = gl_GlobalInvocationID.x; seg < segments; seg += step) {
    const uint tap = seg % taps;
    const uint r = pc.row_first + seg / taps;
    const uint kx = tap % pc.KW;
    const uint ky = tap / pc.KW;
    const uint ox = r % pc.OW;
    const uint oy = (r / pc.OW) % pc.OH;
    const uint f = r / (pc.OW * pc.OH);
    const int iy = int(oy * pc.stride + ky) - int(pc.pad_top);
    const int ix = int(ox * pc.stride + kx) - int(pc.pad);
    const uint len = SEG_LEN;
    const uint out0 = seg * len;
    if (iy >= 0 && ix >= 0 && iy < int(pc.H) && ix < int(pc.W)) {
      const uint in0 = pc.x_first + ((f * pc.H + uint(iy)) * pc.W + uint(ix)) * len;
      for (uint c = 0; c < len; ++c) col[out0 + c] = SEG_READ(in0 + c);
    } else {
      for (uint c = 0; c < len; ++c) col[out0 + c] = ZERO;
    }
  }
}

#version 450
// Bilinear resize of NHWC tensors with align_corners = True:
//   src coordinate = dst index * (in - 1) / (out - 1)   (0 when out == 1)
// Reproduces: F.interpolate(x, size, mode="bilinear", align_corners=True) (every resize of
// the DPT heads, via custom_interpolate), on NHWC data.
//
// Bindings:   0 x [F, IH, IW, C] fp32 texels (R32F, RGBA32F with VEC4; storage with STORAGE_READS)   1 y: pixels [first, first + count) of [F, OH, OW, C]
// Push:       ResizePush { uint F; uint IH; uint IW; uint OH; uint OW; uint C; float sy; float sx; uint first; uint count;
//             uint y_first; } (one dispatch per chunk of output pixels, ops/row_chunks.h: `first` = the chunk's
//             first pixel in the output, y_first = its float index in binding 1)
// Spec:       0 local_size_x
// Dispatch:   x = ceil(count / local_size_x), grid-stride loop over output pixels, each invocation
//             writing the pixel's C channels (the op splits y into bindable chunks of whole pixels).
// Why per pixel: lavapipe has no vector integer division; a per-element unravel cost ~0.25 GB/s.
#extension GL_EXT_samplerless_texture_functions : require  // textureBuffer (samplerBuffer: invalid in SPIR-V 1.6)
#extension GL_GOOGLE_include_directive : require
#include "common/operand_reads.glsl"
layout(local_size_x_id = 0) in;

DECLARE_F32_INPUT(0, X)  // texels, or storage with STORAGE_READS
#ifdef VEC4
// C % 4 == 0: channels move as vec4s (x as RGBA32F texels, C and y_first then count vec4s).
layout(std430, binding = 1) writeonly buffer Y { vec4 y[]; };
#define VALUE vec4
#define LOAD_X(i) X_at4(i)
#else
layout(std430, binding = 1) writeonly buffer Y { float y[]; };
#define VALUE float
#define LOAD_X(i) X_at(i)
#endif

layout(push_constant) uniform Push {
  uint F, IH, IW, OH, OW, C;
  float sy, sx;  // (in - 1) / (out - 1), computed on the host as torch does (area_pixel_compute_scale)
  uint first, count;
  uint y_first;
} pc;

void main() {
  const uint step = gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  for (uint j = gl_GlobalInvocationID.x; j < pc.count; j += step) {
    const uint i = pc.first + j;
    const uint ox = i % pc.OW;
    const uint oy = (i / pc.OW) % pc.OH;
    const uint f = i / (pc.OW * pc.OH);
    const float fy = pc.sy * float(oy), fx = pc.sx * float(ox);
    const uint y0 = min(uint(fy), pc.IH - 1u), x0 = min(uint(fx), pc.IW - 1u);
    const uint y1 = min(y0 + 1u, pc.IH - 1u), x1 = min(x0 + 1u, pc.IW - 1u);
    const float ly = fy - float(y0), lx = fx - float(x0);
    const uint base = f * pc.IH * pc.IW;
    const uint p00 = (base + y0 * pc.IW + x0) * pc.C, p01 = (base + y0 * pc.IW + x1) * pc.C;
    const uint p10 = (base + y1 * pc.IW + x0) * pc.C, p11 = (base + y1 * pc.IW + x1) * pc.C;
    const uint out0 = pc.y_first + j * pc.C;
    for (uint c = 0u; c < pc.C; ++c) {
      const VALUE v00 = LOAD_X(p00 + c), v01 = LOAD_X(p01 + c);
      const VALUE v10 = LOAD_X(p10 + c), v11 = LOAD_X(p11 + c);
      // torch: h0lambda * (w0lambda * v00 + w1lambda * v01) + h1lambda * (w0lambda * v10 + w1lambda * v11)
      y[out0 + c] = (1.0 - ly) * ((1.0 - lx) * v00 + lx * v01) + ly * ((1.0 - lx) * v10 + lx * v11);
    }
  }
}

#version 450
// Strided 2D copy: dst[dst_first + r*dst_stride + c] = src[src_first + r*src_stride + c], c < cols,
// converting between fp32 and fp16 storage where the variant says so (SRC_F16 / DST_F16: the
// aggregator's kept layer outputs in fp16 when fp32 would not fit the device, model/aggregator.h).
// Reproduces: slicing and torch.cat along the last dim (e.g. the aggregator's
// cat([frame_out, global_out], -1) written as two copies into one [.., 2C] tensor).
//
// Bindings:   0 src fp32 (fp16 with SRC_F16)   1 dst fp32 (fp16 with DST_F16)
// Push:       CopyRowsPush { uint rows; uint cols; uint src_first; uint src_stride; uint dst_first; uint dst_stride; }
//             (elements; one dispatch per chunk of rows, ops/row_chunks.h)
// Spec:       0 local_size_x
// Dispatch:   x = ceil(rows*cols / local_size_x), grid-stride loop.
#if defined(SRC_F16) || defined(DST_F16)
#extension GL_EXT_shader_16bit_storage : require
#endif
layout(local_size_x_id = 0) in;

#if defined(VEC4)
// fp32 to fp32 with cols, strides and firsts multiples of 4 (all then count vec4s): one storage
// access per 4 values, which on llvmpipe (a loop over the lanes per access) is ~4x less work.
layout(std430, binding = 0) readonly buffer Src { vec4 src[]; };
layout(std430, binding = 1) writeonly buffer Dst { vec4 dst[]; };
#define STORE(v) (v)
#define LOAD(i) src[i]
#else
#ifdef SRC_F16
layout(std430, binding = 0) readonly buffer Src { float16_t src[]; };
#define LOAD(i) float(src[i])
#else
layout(std430, binding = 0) readonly buffer Src { float src[]; };
#define LOAD(i) src[i]
#endif
#ifdef DST_F16
layout(std430, binding = 1) writeonly buffer Dst { float16_t dst[]; };
#define STORE(v) float16_t(v)
#else
layout(std430, binding = 1) writeonly buffer Dst { float dst[]; };
#define STORE(v) (v)
#endif
#endif

layout(push_constant) uniform Push {
  uint rows;
  uint cols;
  uint src_first;
  uint src_stride;
  uint dst_first;
  uint dst_stride;
} pc;

void main() {
  const uint total = pc.rows * pc.cols;
  const uint stride = gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  for (uint i = gl_GlobalInvocationID.x; i < total; i += stride) {
    const uint r = i / pc.cols, c = i % pc.cols;
    dst[pc.dst_first + r * pc.dst_stride + c] = STORE(LOAD(pc.src_first + r * pc.src_stride + c));
  }
}

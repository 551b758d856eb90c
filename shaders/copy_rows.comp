#version 450
// Strided 2D copy: dst[dst_first + r*dst_stride + c] = src[src_first + r*src_stride + c], c < cols.
// Reproduces: slicing and torch.cat along the last dim (e.g. the aggregator's
// cat([frame_out, global_out], -1) written as two copies into one [.., 2C] tensor).
//
// Bindings:   0 src fp32   1 dst fp32
// Push:       CopyRowsPush { uint rows; uint cols; uint src_first; uint src_stride; uint dst_first; uint dst_stride; }
// Spec:       0 local_size_x
// Dispatch:   x = ceil(rows*cols / local_size_x), grid-stride loop.
layout(local_size_x_id = 0) in;

layout(std430, binding = 0) readonly buffer Src { float src[]; };
layout(std430, binding = 1) writeonly buffer Dst { float dst[]; };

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
    dst[pc.dst_first + r * pc.dst_stride + c] = src[pc.src_first + r * pc.src_stride + c];
  }
}

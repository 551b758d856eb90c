#version 450
// Elementwise ops over a flat fp32 tensor:  y[i] = op(a[i], b[i % b_len]).
// Reproduces: torch.add / torch.mul (b broadcast over leading dims when
// b_len < n, e.g. a bias or a LayerScale gamma), x * alpha, nn.GELU() (erf),
// nn.ReLU, torch.exp, torch.sigmoid, nn.SiLU.
//
// Bindings:   0 a [n] fp32 (read)   1 b [b_len] fp32 (read; ignored by unary ops)   2 y [n] fp32 (write; may alias a)
// Push:       ElementwisePush { uint n; uint b_len; float alpha; uint a_first, b_first, y_first; } (one dispatch
//             per chunk, ops/row_chunks.h: *_first = index of the chunk's first element in each binding;
//             chunks are whole multiples of b_len, so the broadcast index restarts at 0 in each)
// Spec:       0 local_size_x, 1 OP (0 add, 1 mul, 2 scale, 3 gelu, 4 relu, 5 exp, 6 sigmoid, 7 silu)
// Dispatch:   x = min(ceil(n / local_size_x), maxComputeWorkGroupCount.x); grid-stride loop.
#extension GL_GOOGLE_include_directive : require
#include "common/activations.glsl"

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint OP = 0;

layout(std430, binding = 0) readonly buffer A { float a[]; };
layout(std430, binding = 1) readonly buffer B { float b[]; };
layout(std430, binding = 2) writeonly buffer Y { float y[]; };

layout(push_constant) uniform Push {
  uint n;
  uint b_len;
  float alpha;
  uint a_first;
  uint b_first;
  uint y_first;
} pc;

void main() {
  const uint stride = gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  for (uint i = gl_GlobalInvocationID.x; i < pc.n; i += stride) {
    float x = a[pc.a_first + i];
    float r;
    if (OP == 0) r = x + b[pc.b_first + i % pc.b_len];
    else if (OP == 1) r = x * b[pc.b_first + i % pc.b_len];
    else if (OP == 2) r = x * pc.alpha;
    else if (OP == 3) r = vge_gelu(x);
    else if (OP == 4) r = max(x, 0.0);
    else if (OP == 5) r = exp(x);
    else if (OP == 6) r = vge_sigmoid(x);
    else r = x * vge_sigmoid(x);
    y[pc.y_first + i] = r;
  }
}

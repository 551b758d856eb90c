#version 450
// Elementwise ops over a flat fp32 tensor:  y[i] = op(a[i], b[i % b_len]).
// Reproduces: torch.add / torch.mul (b broadcast over leading dims when
// b_len < n, e.g. a bias or a LayerScale gamma), x * alpha, nn.GELU() (erf),
// nn.ReLU, torch.exp, torch.sigmoid, nn.SiLU.
//
// Bindings:   0 a [n] fp32 (read)   1 b [b_len] fp32 (read; ignored by unary ops)   2 y [n] fp32 (write; may alias a)
//             (storage buffers; texel buffers RGBA32F for a and b with VEC4)
// Push:       ElementwisePush { uint n; uint b_len; float alpha; uint a_first, b_first, y_first; } (one dispatch
//             per chunk, ops/row_chunks.h: *_first = index of the chunk's first element in each binding;
//             chunks are whole multiples of b_len, so the broadcast index restarts at 0 in each)
// Spec:       0 local_size_x, 1 OP (0 add, 1 mul, 2 scale, 3 gelu, 4 relu, 5 exp, 6 sigmoid, 7 silu),
//             2 BROADCAST (b_len < n: b's index wraps; 0 skips the modulo, which llvmpipe runs lane by lane)
// Dispatch:   x = min(ceil(n / local_size_x), maxComputeWorkGroupCount.x); grid-stride loop.
// VEC4 (n, b_len and every *_first multiples of 4; all counts and indices then in vec4s): a and b
// read as RGBA32F texels (storage vec4s with STORAGE_READS), y written as vec4s. On llvmpipe each
// storage access is a loop over the lanes, so a vec4 per access moves 4x the data per loop: add
// 2.7x, GELU 1.7x the float path's bandwidth (26M elements, Mesa 22.3, 16 lanes).
#extension GL_EXT_samplerless_texture_functions : require  // textureBuffer (samplerBuffer: invalid in SPIR-V 1.6)
#extension GL_GOOGLE_include_directive : require
#include "common/activations.glsl"
#include "common/operand_reads.glsl"

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint OP = 0;
layout(constant_id = 2) const uint BROADCAST = 1;

#ifdef VEC4
DECLARE_F32_INPUT(0, A)
DECLARE_F32_INPUT(1, B)
layout(std430, binding = 2) writeonly buffer Y { vec4 y[]; };
#define VALUE vec4
#define LOAD_A(i) A_at4(i)
#define LOAD_B(i) B_at4(i)
#else
layout(std430, binding = 0) readonly buffer A { float a[]; };
layout(std430, binding = 1) readonly buffer B { float b[]; };
layout(std430, binding = 2) writeonly buffer Y { float y[]; };
#define VALUE float
#define LOAD_A(i) a[i]
#define LOAD_B(i) b[i]
#endif

// One expression per op, no early returns (llvmpipe masks a function's returns lane by lane).
#define UNARY_OP(x) (OP == 3u ? vge_gelu(x) : OP == 4u ? max(x, 0.0) : OP == 5u ? exp(x) : OP == 6u ? vge_sigmoid(x) : (x) * vge_sigmoid(x))
#ifdef VEC4
vec4 unary_op(vec4 x) { return vec4(UNARY_OP(x.x), UNARY_OP(x.y), UNARY_OP(x.z), UNARY_OP(x.w)); }
#else
float unary_op(float x) { return UNARY_OP(x); }
#endif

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
    const VALUE x = LOAD_A(pc.a_first + i);
    VALUE r;
    if (OP <= 1u) {
      const VALUE v = LOAD_B(pc.b_first + (BROADCAST != 0u ? i % pc.b_len : i));
      r = OP == 0u ? x + v : x * v;
    } else if (OP == 2u) {
      r = x * pc.alpha;
    } else {
      r = unary_op(x);
    }
    y[pc.y_first + i] = r;
  }
}

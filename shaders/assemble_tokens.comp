#version 450
// Builds per-frame token sequences: special tokens first, then patch rows (+ a position embedding):
//   out[f, t, :] = special[sel(f), t, :]                          for t < n_special
//   out[f, t, :] = src[f*src_fstride + src_first + (t - n_special)*C ...] (+ pos[pos_first + (t - n_special)*C ...])
// sel(f) = 0 for frame 0 of the sequence (frame0 + f == 0) and min(1, n_sets-1) for the others (VGGT's
// camera/register pairs). One dispatch per chunk of frames (ops/row_chunks.h).
// Reproduces: torch.cat([cls(+pos0), registers, patches + pos_embed[1:]], 1) of DINOv2's
// prepare_tokens_with_masks, and torch.cat([camera_token, register_token, patch_tokens], 1)
// of the Aggregator (with slice_expand_and_flatten).
//
// Bindings:   0 special [n_sets, n_special, C]   1 src patches   2 pos [.., C] (ignored unless add_pos)   3 out [frames, T, C]
// Push:       AssembleTokensPush { uint frames; uint T; uint n_special; uint C; uint n_sets;
//             uint src_fstride; uint src_first; uint add_pos; uint pos_first; uint out_first; uint frame0; }
//             (strides and *_first in floats, relative to the chunk's bindings)
// Spec:       0 local_size_x
// Dispatch:   x = ceil(frames*T*C / local_size_x), grid-stride loop.
layout(local_size_x_id = 0) in;

layout(std430, binding = 0) readonly buffer Sp { float special[]; };
layout(std430, binding = 1) readonly buffer Src { float src[]; };
layout(std430, binding = 2) readonly buffer Pos { float pos[]; };
layout(std430, binding = 3) writeonly buffer Out { float o[]; };

layout(push_constant) uniform Push {
  uint frames;
  uint T;
  uint n_special;
  uint C;
  uint n_sets;
  uint src_fstride;
  uint src_first;
  uint add_pos;
  uint pos_first;
  uint out_first;
  uint frame0;
} pc;

void main() {
  const uint total = pc.frames * pc.T * pc.C;
  const uint stride = gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  for (uint i = gl_GlobalInvocationID.x; i < total; i += stride) {
    const uint c = i % pc.C;
    const uint t = (i / pc.C) % pc.T;
    const uint f = i / (pc.C * pc.T);
    float v;
    if (t < pc.n_special) {
      const uint set = pc.frame0 + f == 0u ? 0u : min(1u, pc.n_sets - 1u);
      v = special[(set * pc.n_special + t) * pc.C + c];
    } else {
      const uint p = t - pc.n_special;
      v = src[f * pc.src_fstride + pc.src_first + p * pc.C + c];
      if (pc.add_pos != 0u) v += pos[pc.pos_first + p * pc.C + c];
    }
    o[pc.out_first + i] = v;
  }
}

#pragma once
// Token assembly of the ViTs (shaders/assemble_tokens.comp): special tokens + patch rows
// (+ pos embed) per frame.
#include <cstdint>

#include "runtime/recorder.h"
#include "runtime/tensor.h"

namespace vge::ops {

struct AssembleTokensPush {
  uint32_t frames, T, n_special, C, n_sets, src_fstride, src_first, add_pos, pos_first;
  uint32_t out_first;  // float index of the chunk's first frame in the out binding
  uint32_t frame0;     // index of the chunk's first frame in the sequence (frame 0 takes special set 0)
};
static_assert(sizeof(AssembleTokensPush) <= 128);

struct TokenSource {
  TensorView data;
  int64_t frame_stride = 0;  // floats between frames
  int64_t first = 0;         // float offset of frame 0's first patch row
};

// out [F, T, C]: rows t < n_special from special [n_sets, n_special, C] (frame 0 takes set 0,
// others set min(1, n_sets-1)), then T - n_special patch rows from `src` (+ pos rows from
// pos_first when pos is given).
void assemble_tokens(Recorder& rec, const TensorView& special, const TokenSource& src, const TensorView* pos,
                     int64_t pos_first, const TensorView& out);

}  // namespace vge::ops

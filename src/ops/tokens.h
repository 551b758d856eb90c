#pragma once
// Token plumbing of the ViTs, each one small shader:
//   patch_im2col    (shaders/patch_im2col.comp)    ImageNet normalisation + unfold for the patch-embed GEMM
//   assemble_tokens (shaders/assemble_tokens.comp) special tokens + patch rows (+ pos embed) per frame
//   copy_rows       (shaders/copy_rows.comp)       strided 2D copies: slices and concats along the last dim
#include <array>
#include <cstdint>

#include "runtime/recorder.h"
#include "runtime/tensor.h"

namespace vge::ops {

struct PatchIm2colPush {
  uint32_t frames, H, W, ps, gh, gw;
  uint32_t img_first, col_first;  // float index of the chunk's first frame in each binding
  float mean[4];
  float inv_std[4];
};
static_assert(sizeof(PatchIm2colPush) <= 128);

struct AssembleTokensPush {
  uint32_t frames, T, n_special, C, n_sets, src_fstride, src_first, add_pos, pos_first;
  uint32_t out_first;  // float index of the chunk's first frame in the out binding
  uint32_t frame0;     // index of the chunk's first frame in the sequence (frame 0 takes special set 0)
};
static_assert(sizeof(AssembleTokensPush) <= 128);

struct CopyRowsPush {
  uint32_t rows, cols, src_first, src_stride, dst_first, dst_stride;
};
static_assert(sizeof(CopyRowsPush) <= 128);

// images [F, 3, H, W] in [0,1] → col [F * (H/ps) * (W/ps), 3*ps*ps], normalised by mean/std per channel.
void patch_im2col(Recorder& rec, const TensorView& images, int64_t patch, const std::array<float, 3>& mean,
                  const std::array<float, 3>& std, const TensorView& col);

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

// dst[dst_first + r*dst_stride + c] = src[src_first + r*src_stride + c] for r < rows, c < cols (elements):
// F32 -> F32, or F32 <-> F16 (rounded to nearest even, widened exactly; needs 16-bit storage).
void copy_rows(Recorder& rec, const TensorView& src, int64_t src_first, int64_t src_stride, const TensorView& dst,
               int64_t dst_first, int64_t dst_stride, int64_t rows, int64_t cols);

}  // namespace vge::ops

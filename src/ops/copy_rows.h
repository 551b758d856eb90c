#pragma once
// Strided 2D copies (shaders/copy_rows.comp): slices and concats along the last dim.
#include <cstdint>

#include "runtime/recorder.h"
#include "runtime/tensor.h"

namespace vge::ops {

struct CopyRowsPush {
  uint32_t rows, cols, src_first, src_stride, dst_first, dst_stride;
};
static_assert(sizeof(CopyRowsPush) <= 128);

// dst[dst_first + r*dst_stride + c] = src[src_first + r*src_stride + c] for r < rows, c < cols (elements):
// F32 -> F32, or F32 <-> F16 (rounded to nearest even, widened exactly; needs 16-bit storage).
void copy_rows(Recorder& rec, const TensorView& src, int64_t src_first, int64_t src_stride, const TensorView& dst,
               int64_t dst_first, int64_t dst_stride, int64_t rows, int64_t cols);

}  // namespace vge::ops

#pragma once
// Bilinear resize of the DPT heads on NHWC tensors, align_corners=True (shaders/resize_bilinear.comp).
#include <cstdint>

#include "runtime/recorder.h"
#include "runtime/tensor.h"

namespace vge::ops {

struct ResizePush {
  uint32_t F, IH, IW, OH, OW, C;
  float sy, sx;
  uint32_t first, count;  // output pixels of this chunk
  uint32_t y_first;       // float index of the chunk's first pixel in the output binding
};
static_assert(sizeof(ResizePush) <= 128);

// x [F, IH, IW, C] → y [F, OH, OW, C].
void resize_bilinear(Recorder& rec, const TensorView& x, const TensorView& y);

}  // namespace vge::ops

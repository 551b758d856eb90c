#pragma once
// The tracker's CorrBlock pyramid levels (vggt/heads/track_modules; shaders/avg_pool2x2_nhwc.comp)
// on NHWC feature maps [frames, H, W, C].
#include <cstdint>

#include "runtime/recorder.h"
#include "runtime/tensor.h"

namespace vge::ops {

struct AvgPoolPush {
  uint32_t F, IH, IW, C;
  uint32_t x_first, y_first;  // float index of the chunk's first frame in each binding
};
static_assert(sizeof(AvgPoolPush) <= 128);

// F.avg_pool2d(kernel_size=2, stride=2): x [F, H, W, C] → y [F, H/2, W/2, C] (sizes floor).
void avg_pool2x2_nhwc(Recorder& rec, const TensorView& x, const TensorView& y);

}  // namespace vge::ops

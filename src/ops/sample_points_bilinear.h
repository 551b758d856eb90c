#pragma once
// The tracker's sample_features4d, query features (vggt/heads/track_modules;
// shaders/sample_points_bilinear.comp).
// Feature maps are NHWC [frames, H, W, C]; coordinates are (x, y) in pixels of the map,
// align_corners=True (pixel centres at integers), as bilinear_sampler uses them.
#include <cstdint>

#include "runtime/recorder.h"
#include "runtime/tensor.h"

namespace vge::ops {

struct SamplePointsPush {
  uint32_t P, frames, H, W, C, border;
  float sx, sy;
};
static_assert(sizeof(SamplePointsPush) <= 128);

enum class Padding : uint32_t { Zeros = 0, Border = 1 };

// F.grid_sample(bilinear, align_corners=True) at points [P, 2]: out [P, C]; point p reads
// frame p % frames of map [frames.., H, W, C] (map.shape[0] >= frames).
void sample_points_bilinear(Recorder& rec, const TensorView& map, int64_t frames, const TensorView& points,
                            Padding padding, const TensorView& out);

}  // namespace vge::ops

#pragma once
// The tracker's feature-map sampling (vggt/heads/track_modules), each one small shader:
//   avg_pool2x2_nhwc       (shaders/avg_pool2x2_nhwc.comp)       CorrBlock's pyramid levels
//   sample_points_bilinear (shaders/sample_points_bilinear.comp) sample_features4d (query features)
//   corr_sample            (shaders/corr_sample.comp)            CorrBlock.corr_sample, one level
// Feature maps are NHWC [frames, H, W, C]; coordinates are (x, y) in pixels of the map,
// align_corners=True (pixel centres at integers), as bilinear_sampler uses them.
#include <cstdint>

#include "runtime/recorder.h"
#include "runtime/tensor.h"

namespace vge::ops {

struct AvgPoolPush {
  uint32_t F, IH, IW, C;
  uint32_t x_first, y_first;  // float index of the chunk's first frame in each binding
};
static_assert(sizeof(AvgPoolPush) <= 128);

struct SamplePointsPush {
  uint32_t P, frames, H, W, C, border;
  float sx, sy;
};
static_assert(sizeof(SamplePointsPush) <= 128);

struct CorrSamplePush {
  uint32_t P, frames, H, W, C, radius, out_stride, out_offset;
  float level_scale, inv_sqrt_c;
  uint32_t fmap_first, frame0, nframes;  // the chunk of frames bound (ops/row_chunks.h)
};
static_assert(sizeof(CorrSamplePush) <= 128);

// F.avg_pool2d(kernel_size=2, stride=2): x [F, H, W, C] → y [F, H/2, W/2, C] (sizes floor).
void avg_pool2x2_nhwc(Recorder& rec, const TensorView& x, const TensorView& y);

enum class Padding : uint32_t { Zeros = 0, Border = 1 };

// F.grid_sample(bilinear, align_corners=True) at points [P, 2]: out [P, C]; point p reads
// frame p % frames of map [frames.., H, W, C] (map.shape[0] >= frames).
void sample_points_bilinear(Recorder& rec, const TensorView& map, int64_t frames, const TensorView& points,
                            Padding padding, const TensorView& out);

// One CorrBlock level for track-major points (p = n*S + s, S = fmap.shape[0]):
// out[p, out_offset + i*(2r+1) + j] = bilinear zero-padded sample of <feats[p], fmap[s]>/sqrt(C)
// at coords[p] * level_scale + (i - r, j - r). feats [P, C], coords [P, 2], out [P, out_stride].
void corr_sample(Recorder& rec, const TensorView& fmap, const TensorView& feats, const TensorView& coords,
                 float level_scale, int64_t radius, const TensorView& out, int64_t out_offset);

}  // namespace vge::ops

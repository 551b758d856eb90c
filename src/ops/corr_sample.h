#pragma once
// The tracker's CorrBlock.corr_sample, one level (vggt/heads/track_modules; shaders/corr_sample.comp).
// Feature maps are NHWC [frames, H, W, C]; coordinates are (x, y) in pixels of the map,
// align_corners=True (pixel centres at integers), as bilinear_sampler uses them.
#include <cstdint>

#include "runtime/recorder.h"
#include "runtime/tensor.h"

namespace vge::ops {

struct CorrSamplePush {
  uint32_t P, frames, H, W, C, radius, out_stride, out_offset;
  float level_scale, inv_sqrt_c;
  uint32_t fmap_first, frame0, nframes;  // the chunk of frames bound (ops/row_chunks.h)
};
static_assert(sizeof(CorrSamplePush) <= 128);

// One CorrBlock level for track-major points (p = n*S + s, S = fmap.shape[0]):
// out[p, out_offset + i*(2r+1) + j] = bilinear zero-padded sample of <feats[p], fmap[s]>/sqrt(C)
// at coords[p] * level_scale + (i - r, j - r). feats [P, C], coords [P, 2], out [P, out_stride].
void corr_sample(Recorder& rec, const TensorView& fmap, const TensorView& feats, const TensorView& coords,
                 float level_scale, int64_t radius, const TensorView& out, int64_t out_offset);

}  // namespace vge::ops

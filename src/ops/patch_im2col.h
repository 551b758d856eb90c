#pragma once
// The patch embed's input (shaders/patch_im2col.comp): ImageNet normalisation + unfold for the
// patch-embed GEMM.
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

// images [F, 3, H, W] in [0,1] → col [F * (H/ps) * (W/ps), 3*ps*ps], normalised by mean/std per channel.
void patch_im2col(Recorder& rec, const TensorView& images, int64_t patch, const std::array<float, 3>& mean,
                  const std::array<float, 3>& std, const TensorView& col);

}  // namespace vge::ops

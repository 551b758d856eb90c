#pragma once
// Conv2d of the DPT heads on NHWC tensors: im2col (shaders/conv2d.comp) + the GEMM, 1×1 convs
// straight to the GEMM. NHWC keeps a pixel's channels contiguous, so every conv is one GEMM over pixels.
#include <cstdint>
#include <vector>

#include "ops/gemm.h"
#include "runtime/recorder.h"
#include "runtime/tensor.h"

namespace vge::ops {

struct Im2colPush {
  uint32_t rows, row_first, H, W, C, OH, OW, KH, KW, stride, pad, pad_top;
  uint32_t x_first;  // elements read (vec4s with VEC4, else floats) before the first frame inside x's binding
};
static_assert(sizeof(Im2colPush) <= 128);

// Host-side weight layout (once per model load).
// Conv2d weight [OC, C, KH, KW] → [OC, KH*KW*C] (the im2col column order).
std::vector<float> conv_weight_to_gemm(const std::vector<float>& w, int64_t OC, int64_t C, int64_t KH, int64_t KW);

struct Conv2dShape {
  int64_t kh = 3, kw = 3, stride = 1, pad = 1;
};

// x [F, H, W, C], weight [OC, KH*KW*C] (conv_weight_to_gemm; fp32 or quantised, ops/gemm_weight.h),
// y [F, OH, OW, OC].
void conv2d(Recorder& rec, const TensorView& x, const GemmWeight& weight, const TensorView* bias,
            const Conv2dShape& s, const TensorView& y, Activation act = Activation::None);
inline void conv2d(Recorder& rec, const TensorView& x, const TensorView& weight, const TensorView* bias,
                   const Conv2dShape& s, const TensorView& y, Activation act = Activation::None) {
  conv2d(rec, x, GemmWeight(weight), bias, s, y, act);
}

}  // namespace vge::ops

#pragma once
// Convolutions and resampling of the DPT heads on NHWC tensors:
//   conv2d            im2col (shaders/im2col_nhwc.comp) + the GEMM, 1×1 convs straight to the GEMM
//   conv_transpose2d  kernel == stride: the GEMM + a scatter (shaders/pixel_shuffle.comp)
//   resize_bilinear   align_corners=True (shaders/resize_bilinear.comp)
// NHWC keeps a pixel's channels contiguous, so every conv is one GEMM over pixels.
#include <cstdint>
#include <vector>

#include "ops/gemm.h"
#include "runtime/recorder.h"
#include "runtime/tensor.h"

namespace vge::ops {

struct Im2colPush {
  uint32_t rows, row_first, H, W, C, OH, OW, KH, KW, stride, pad;
};
static_assert(sizeof(Im2colPush) <= 128);

struct PixelShufflePush {
  uint32_t F, h, w, k, OC;
  uint32_t dst_first;  // float index of the chunk's first frame in the output binding
};
static_assert(sizeof(PixelShufflePush) <= 128);

struct ResizePush {
  uint32_t F, IH, IW, OH, OW, C;
  float sy, sx;
  uint32_t first, count;  // output pixels of this chunk
  uint32_t y_first;       // float index of the chunk's first pixel in the output binding
};
static_assert(sizeof(ResizePush) <= 128);

// Host-side weight layouts (once per model load).
// Conv2d weight [OC, C, KH, KW] → [OC, KH*KW*C] (the im2col column order).
std::vector<float> conv_weight_to_gemm(const std::vector<float>& w, int64_t OC, int64_t C, int64_t KH, int64_t KW);
// ConvTranspose2d weight [C, OC, k, k] → [k*k*OC, C] (rows (ky, kx, oc)); bias [OC] → [k*k*OC].
std::vector<float> conv_transpose_weight_to_gemm(const std::vector<float>& w, int64_t C, int64_t OC, int64_t k);
std::vector<float> tile_bias(const std::vector<float>& bias, int64_t times);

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

// x [F, h, w, C], weight [k*k*OC, C] (fp32 or quantised), bias [k*k*OC] or null, y [F, h*k, w*k, OC].
void conv_transpose2d(Recorder& rec, const TensorView& x, const GemmWeight& weight, const TensorView* bias, int64_t k,
                      const TensorView& y);
inline void conv_transpose2d(Recorder& rec, const TensorView& x, const TensorView& weight, const TensorView* bias,
                             int64_t k, const TensorView& y) {
  conv_transpose2d(rec, x, GemmWeight(weight), bias, k, y);
}

// x [F, IH, IW, C] → y [F, OH, OW, C].
void resize_bilinear(Recorder& rec, const TensorView& x, const TensorView& y);

}  // namespace vge::ops

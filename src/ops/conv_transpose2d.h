#pragma once
// ConvTranspose2d of the DPT heads on NHWC tensors, kernel == stride: the GEMM + a scatter
// (shaders/conv_transpose2d.comp).
#include <cstdint>
#include <vector>

#include "ops/gemm.h"
#include "runtime/recorder.h"
#include "runtime/tensor.h"

namespace vge::ops {

struct PixelShufflePush {
  uint32_t F, h, w, k, OC;
  uint32_t dst_first;  // float index of the chunk's first frame in the output binding
};
static_assert(sizeof(PixelShufflePush) <= 128);

// Host-side weight layouts (once per model load).
// ConvTranspose2d weight [C, OC, k, k] → [k*k*OC, C] (rows (ky, kx, oc)); bias [OC] → [k*k*OC].
std::vector<float> conv_transpose_weight_to_gemm(const std::vector<float>& w, int64_t C, int64_t OC, int64_t k);
std::vector<float> tile_bias(const std::vector<float>& bias, int64_t times);

// x [F, h, w, C], weight [k*k*OC, C] (fp32 or quantised), bias [k*k*OC] or null, y [F, h*k, w*k, OC].
void conv_transpose2d(Recorder& rec, const TensorView& x, const GemmWeight& weight, const TensorView* bias, int64_t k,
                      const TensorView& y);
inline void conv_transpose2d(Recorder& rec, const TensorView& x, const TensorView& weight, const TensorView* bias,
                             int64_t k, const TensorView& y) {
  conv_transpose2d(rec, x, GemmWeight(weight), bias, k, y);
}

}  // namespace vge::ops

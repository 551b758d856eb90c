#pragma once
// Row-wise LayerNorm (shaders/layer_norm.comp) over the last dimension in fp32.
#include "runtime/recorder.h"
#include "runtime/tensor.h"

namespace vge::ops {

struct LayerNormPush {
  uint32_t rows;
  uint32_t C;
  float eps;
  uint32_t affine;
  uint32_t x_first, y_first;  // float index of the chunk's first row in each binding
};
static_assert(sizeof(LayerNormPush) <= 128);

// nn.LayerNorm(C, eps): weight/bias null for elementwise_affine=False. y may be x.
void layer_norm(Recorder& rec, const TensorView& x, const TensorView* weight, const TensorView* bias,
                float eps, const TensorView& y);

}  // namespace vge::ops

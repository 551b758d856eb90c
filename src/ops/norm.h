#pragma once
// Row-wise normalisations: LayerNorm (shaders/layernorm.comp) and softmax
// (shaders/softmax.comp), both over the last dimension in fp32.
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

struct SoftmaxPush {
  uint32_t rows;
  uint32_t C;
  float scale;
  uint32_t x_first, y_first;
};
static_assert(sizeof(SoftmaxPush) <= 128);

// nn.LayerNorm(C, eps): weight/bias null for elementwise_affine=False. y may be x.
void layer_norm(Recorder& rec, const TensorView& x, const TensorView* weight, const TensorView* bias,
                float eps, const TensorView& y);

// softmax(x * scale, dim=-1). y may be x.
void softmax(Recorder& rec, const TensorView& x, float scale, const TensorView& y);

}  // namespace vge::ops

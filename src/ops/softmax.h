#pragma once
// Row-wise softmax (shaders/softmax.comp) over the last dimension in fp32.
#include "runtime/recorder.h"
#include "runtime/tensor.h"

namespace vge::ops {

struct SoftmaxPush {
  uint32_t rows;
  uint32_t C;
  float scale;
  uint32_t x_first, y_first;
};
static_assert(sizeof(SoftmaxPush) <= 128);

// softmax(x * scale, dim=-1). y may be x.
void softmax(Recorder& rec, const TensorView& x, float scale, const TensorView& y);

}  // namespace vge::ops

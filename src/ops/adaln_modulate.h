#pragma once
// adaLN modulation of the camera head (shaders/adaln_modulate.comp).
#include "runtime/recorder.h"
#include "runtime/tensor.h"

namespace vge::ops {

struct AdalnPush {
  uint32_t rows, C;
  float eps;
  uint32_t x_first, mod_first, y_first;  // float index of the chunk's first row in each binding
};
static_assert(sizeof(AdalnPush) <= 128);

// y = gate * (LayerNorm(x, no affine, eps) * (1 + scale) + shift) + x with
// mod = [shift | scale | gate] along the last dim: x [rows, C], mod [rows, 3C].
void adaln_modulate(Recorder& rec, const TensorView& x, const TensorView& mod, float eps, const TensorView& y);

}  // namespace vge::ops

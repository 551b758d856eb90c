#pragma once
// Elementwise fp32 ops (shaders/elementwise.comp).
#include "runtime/recorder.h"
#include "runtime/tensor.h"

namespace vge::ops {

enum class Elementwise : uint32_t { Add = 0, Mul = 1, Scale = 2, Gelu = 3, Relu = 4, Exp = 5, Sigmoid = 6, Silu = 7 };

struct ElementwisePush {
  uint32_t n;
  uint32_t b_len;
  float alpha;
  uint32_t a_first, b_first, y_first;  // index of the chunk's first element in each binding
};
static_assert(sizeof(ElementwisePush) <= 128);

// y = a + b, a * b: b has a's numel or broadcasts along a's leading dims (b.numel() divides a.numel()).
void add(Recorder& rec, const TensorView& a, const TensorView& b, const TensorView& y);
void mul(Recorder& rec, const TensorView& a, const TensorView& b, const TensorView& y);
// y = a * alpha
void scale(Recorder& rec, const TensorView& a, float alpha, const TensorView& y);
// y = act(a) for Gelu (erf), Relu, Exp, Sigmoid, Silu.
void unary(Recorder& rec, Elementwise op, const TensorView& a, const TensorView& y);

}  // namespace vge::ops

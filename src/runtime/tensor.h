#pragma once
// Device tensors: a dtype, a row-major shape and a buffer range. Tensor owns
// its memory; TensorView is what ops take, so slices (frames, token ranges,
// QKV parts) are views of one allocation, never copies.
#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

#include "runtime/dtype.h"  // DType, Shape, numel, shape_string
#include "runtime/memory.h"

namespace vge {

class Context;

struct TensorView {
  BufferSpan span;
  Shape shape;
  DType dtype = DType::F32;

  int64_t numel() const { return vge::numel(shape); }
  int64_t dim(int i) const { return shape.at(i < 0 ? shape.size() + i : i); }
  size_t bytes() const { return size_t(numel()) * dtype_size(dtype); }
  // Rows [first, first+count) of the leading dimension, as a view.
  TensorView rows(int64_t first, int64_t count) const;
  TensorView reshaped(Shape s) const;
};

class Tensor {
 public:
  Tensor() = default;
  Tensor(Context& ctx, Shape shape, DType dtype, const std::string& name);

  // fp32 host data into an F32 tensor, or into an F16 one (rounded to nearest even: f32_to_f16).
  static Tensor from_host(Context& ctx, Shape shape, const float* data, const std::string& name,
                          DType dtype = DType::F32);

  // Of an unallocated tensor (a released weight): a view without a buffer, which ops may check
  // and a dispatch refuses by name (Recorder), rather than an out-of-range error here.
  TensorView view() const { return TensorView{buffer_ ? buffer_.span(0, bytes()) : BufferSpan{}, shape_, dtype_}; }
  operator TensorView() const { return view(); }  // NOLINT: a tensor is usable where a view is
  const Shape& shape() const { return shape_; }
  DType dtype() const { return dtype_; }
  int64_t numel() const { return vge::numel(shape_); }
  size_t bytes() const { return size_t(numel()) * dtype_size(dtype_); }
  const std::string& name() const { return name_; }
  bool allocated() const { return bool(buffer_); }  // false: default-made, moved from or released

  void upload(Context& ctx, const void* data, size_t bytes);
  std::vector<float> to_host(Context& ctx) const;  // F32 tensors, or F16 ones widened to fp32

 private:
  Buffer buffer_;
  Shape shape_;
  DType dtype_ = DType::F32;
  std::string name_;
};

}  // namespace vge

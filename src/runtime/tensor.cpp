#include "runtime/tensor.h"

#include "runtime/context.h"
#include "runtime/vk_check.h"

namespace vge {

TensorView TensorView::rows(int64_t first, int64_t count) const {
  if (shape.empty() || first < 0 || count < 0 || first + count > shape[0])
    throw Error("rows [" + std::to_string(first) + ", +" + std::to_string(count) + ") of a tensor " +
                shape_string(shape));
  const size_t row_bytes = shape[0] ? bytes() / size_t(shape[0]) : 0;
  TensorView v = *this;
  v.shape[0] = count;
  v.span = span.sub(first * row_bytes, count * row_bytes);
  return v;
}

TensorView TensorView::reshaped(Shape s) const {
  if (vge::numel(s) != numel())
    throw Error("cannot reshape " + shape_string(shape) + " to " + shape_string(s));
  TensorView v = *this;
  v.shape = std::move(s);
  return v;
}

Tensor::Tensor(Context& ctx, Shape shape, DType dtype, const std::string& name)
    : shape_(std::move(shape)), dtype_(dtype), name_(name) {
  buffer_ = ctx.allocate(bytes(), name);
}

Tensor Tensor::from_host(Context& ctx, Shape shape, const float* data, const std::string& name) {
  Tensor t(ctx, std::move(shape), DType::F32, name);
  t.upload(ctx, data, t.bytes());
  return t;
}

void Tensor::upload(Context& ctx, const void* data, size_t n) {
  if (n != bytes())
    throw Error("tensor " + name_ + " " + shape_string(shape_) + " " + dtype_name(dtype_) +
                ": upload of " + std::to_string(n) + " bytes, expected " + std::to_string(bytes()));
  ctx.upload(view().span, data, n);
}

std::vector<float> Tensor::to_host(Context& ctx) const {
  if (dtype_ != DType::F32) throw Error("tensor " + name_ + ": to_host() reads F32 tensors only");
  std::vector<float> out(static_cast<size_t>(numel()));
  ctx.download(view().span, out.data(), bytes());
  return out;
}

}  // namespace vge

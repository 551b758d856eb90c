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

Tensor Tensor::from_host(Context& ctx, Shape shape, const float* data, const std::string& name, DType dtype) {
  if (dtype != DType::F32 && dtype != DType::F16)
    throw Error("tensor " + name + ": from_host() writes F32 or F16 tensors, not " + dtype_name(dtype));
  Tensor t(ctx, std::move(shape), dtype, name);
  if (dtype == DType::F32) {
    t.upload(ctx, data, t.bytes());
  } else {
    std::vector<uint16_t> h(static_cast<size_t>(t.numel()));
    for (size_t i = 0; i < h.size(); ++i) h[i] = f32_to_f16(data[i]);
    t.upload(ctx, h.data(), t.bytes());
  }
  return t;
}

void Tensor::upload(Context& ctx, const void* data, size_t n) {
  if (n != bytes())
    throw Error("tensor " + name_ + " " + shape_string(shape_) + " " + dtype_name(dtype_) +
                ": upload of " + std::to_string(n) + " bytes, expected " + std::to_string(bytes()));
  ctx.upload(view().span, data, n);
}

std::vector<float> Tensor::to_host(Context& ctx) const {
  std::vector<float> out(static_cast<size_t>(numel()));
  if (dtype_ == DType::F16) {
    std::vector<uint16_t> h(out.size());
    ctx.download(view().span, h.data(), bytes());
    for (size_t i = 0; i < h.size(); ++i) out[i] = f16_to_f32(h[i]);
    return out;
  }
  if (dtype_ != DType::F32) throw Error("tensor " + name_ + ": to_host() reads F32 or F16 tensors only");
  ctx.download(view().span, out.data(), bytes());
  return out;
}

}  // namespace vge

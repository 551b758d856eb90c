#include "runtime/tensor.h"

#include "runtime/context.h"
#include "runtime/vk_check.h"

namespace vge {

size_t dtype_size(DType t) {
  switch (t) {
    case DType::F32: case DType::I32: return 4;
    case DType::F16: case DType::BF16: return 2;
    case DType::I8: case DType::U8: return 1;
    case DType::I64: return 8;
  }
  return 0;
}

const char* dtype_name(DType t) {
  switch (t) {
    case DType::F32: return "F32";
    case DType::F16: return "F16";
    case DType::BF16: return "BF16";
    case DType::I8: return "I8";
    case DType::U8: return "U8";
    case DType::I32: return "I32";
    case DType::I64: return "I64";
  }
  return "?";
}

int64_t numel(const Shape& s) {
  int64_t n = 1;
  for (auto d : s) n *= d;
  return n;
}

std::string shape_string(const Shape& s) {
  std::string r = "[";
  for (size_t i = 0; i < s.size(); ++i) r += (i ? ", " : "") + std::to_string(s[i]);
  return r + "]";
}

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

#include "model/capture.h"

#include "ops/copy_rows.h"
#include "runtime/context.h"
#include "runtime/vk_check.h"

namespace vge::model {

void Capture::keep(Recorder& rec, const std::string& name, const TensorView& view, Shape shape) {
  Tensor t(ctx_, std::move(shape), DType::F32, name);
  if (t.numel() != view.numel()) throw Error("capture " + name + ": size mismatch");
  ops::copy_rows(rec, view, 0, view.numel(), t, 0, t.numel(), 1, view.numel());
  tensors_.insert_or_assign(name, std::move(t));
}

std::vector<float> Capture::host(const std::string& name) const {
  auto it = tensors_.find(name);
  if (it == tensors_.end()) throw Error("capture: no tensor " + name);
  return it->second.to_host(ctx_);
}

void Capture::put_host(const std::string& name, Shape shape, const std::vector<float>& values) {
  tensors_.insert_or_assign(name, Tensor::from_host(ctx_, std::move(shape), values.data(), name));
}

}  // namespace vge::model

#pragma once
// Named intermediate tensors a forward pass can hand out (tests compare them with
// the golden fixture's inter.* tensors; `vggt-edge infer` can write them).
#include <map>
#include <string>
#include <vector>

#include "runtime/recorder.h"
#include "runtime/tensor.h"

namespace vge::model {

class Capture {
 public:
  explicit Capture(Context& ctx) : ctx_(ctx) {}
  // Copies `view` (shape `shape`) into a tensor kept under `name`; recorded on `rec`.
  void keep(Recorder& rec, const std::string& name, const TensorView& view, Shape shape);
  const std::map<std::string, Tensor>& tensors() const { return tensors_; }
  std::vector<float> host(const std::string& name) const;
  void put_host(const std::string& name, Shape shape, const std::vector<float>& values);

 private:
  Context& ctx_;
  std::map<std::string, Tensor> tensors_;
};

}  // namespace vge::model

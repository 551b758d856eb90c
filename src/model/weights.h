#pragma once
// Checkpoint tensors by their official names (`aggregator.frame_blocks.3.attn.qkv.weight`),
// read from a mmap'd safetensors file and uploaded to the device on first use.
// F16/BF16 checkpoints are widened to F32 on upload (the fp32 kernels' input).
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "io/safetensors.h"
#include "runtime/context.h"
#include "runtime/tensor.h"

namespace vge::model {

class Weights {
 public:
  Weights(Context& ctx, std::shared_ptr<const io::SafetensorsFile> file);

  // Device tensor (cached). Throws vge::Error "<file>: missing tensor <name>" when absent,
  // and when `expected` is given and the stored shape differs.
  const Tensor& get(const std::string& name, const Shape& expected = {});
  // Host copy in fp32 (for the few parameters prepared on the host: tokens, pos embed).
  std::vector<float> host(const std::string& name) const;
  Shape shape(const std::string& name) const;
  bool contains(const std::string& name) const { return file_->contains(name); }

  // A tensor computed on the host from checkpoint values (packed qk-norm params, the
  // interpolated pos embed, special tokens), cached under `key` like a checkpoint tensor.
  const Tensor& derived(const std::string& key, Shape shape, const std::vector<float>& values);
  bool has_cached(const std::string& key) const { return cache_.count(key) != 0; }
  Context& ctx() const { return ctx_; }

  // Drops cached device tensors whose name starts with `prefix` (memory-lean inference).
  void release(const std::string& prefix);

  // Streaming: modules load their weights just before they run and release them
  // after, so device memory holds one block's weights at a time (how VGGT-1B's 5 GB
  // of fp32 weights run inside lavapipe's 2 GiB heap). Resident: everything stays.
  // Default: streaming when the checkpoint (as fp32) would take over half the budget.
  bool streaming() const { return streaming_; }
  void set_streaming(bool on) { streaming_ = on; }
  // After a module ran: release its weights when streaming.
  void done_with(const std::string& prefix) {
    if (streaming_) release(prefix);
  }
  size_t device_bytes() const;
  const io::SafetensorsFile& file() const { return *file_; }

 private:
  Context& ctx_;
  std::shared_ptr<const io::SafetensorsFile> file_;
  std::map<std::string, Tensor> cache_;
  bool streaming_ = false;
};

}  // namespace vge::model

#pragma once
// One Vulkan device ready for compute: instance (+ validation when asked),
// the chosen physical device and its capabilities, a compute queue, the
// memory allocator and the kernel (pipeline) cache. Everything else in the
// engine takes a Context&.
#include <vulkan/vulkan.h>

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "runtime/device_caps.h"
#include "runtime/instance.h"
#include "runtime/kernel_options.h"
#include "runtime/memory.h"
#include "runtime/pipeline.h"

namespace vge {

struct ContextOptions {
  bool validation = validation_requested();  // VGGT_EDGE_VALIDATE=1
  std::string device;                        // default: VGGT_EDGE_DEVICE, else automatic
  KernelOptions kernels = KernelOptions::from_environment();  // VGGT_EDGE_GEMM_KERNEL, ... (read once)
};

class Context {
 public:
  explicit Context(const ContextOptions& options = {});
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  // Every device the loader sees (for `vggt-edge info`); does not create a device.
  static std::vector<DeviceCaps> enumerate(const Instance& instance);

  const DeviceCaps& caps() const { return caps_; }
  size_t device_index() const { return device_index_; }
  VkDevice device() const { return device_; }
  VkPhysicalDevice physical_device() const { return physical_; }
  VkQueue queue() const { return queue_; }
  uint32_t queue_family() const { return caps_.compute_queue_family; }
  VkCommandPool command_pool() const { return command_pool_; }
  Allocator& allocator() { return *allocator_; }
  Instance& instance() { return *instance_; }

  // Number of validation errors/warnings so far (0 when validation is off).
  int validation_messages() const { return instance_->validation_messages(); }

  // The kernel choices the ops follow (runtime/kernel_options.h). Set them between recordings:
  // a Recorder's dispatches keep the kernels they were recorded with.
  const KernelOptions& kernel_options() const { return kernel_options_; }
  void set_kernel_options(const KernelOptions& options) { kernel_options_ = options; }

  // Built once per spec, then cached.
  const Kernel& kernel(const KernelSpec& spec);
  // Called with each spec this context builds a pipeline for (not for cached ones); empty: none.
  // On llvmpipe a new pipeline is compiled at its first dispatch (pipeline/first_run_shaders.h).
  void set_kernel_observer(std::function<void(const KernelSpec&)> observer) { kernel_observer_ = std::move(observer); }

  Buffer allocate(VkDeviceSize bytes, const std::string& what) { return allocator_->allocate(bytes, what); }
  // Host <-> device copies: direct memcpy on host-visible memory, staging otherwise.
  void upload(const BufferSpan& dst, const void* src, VkDeviceSize bytes);
  void download(const BufferSpan& src, void* dst, VkDeviceSize bytes);

  // Records with `fn`, submits once and waits (used for staging copies).
  template <class Fn>
  void submit_now(Fn&& fn) {
    VkCommandBuffer cb = begin_one_shot();
    fn(cb);
    end_one_shot(cb);
  }

 private:
  VkCommandBuffer begin_one_shot();
  void end_one_shot(VkCommandBuffer cb);
  void create_device();
  void staging_copy(const BufferSpan& device_span, void* host, VkDeviceSize bytes, bool to_device);

  std::unique_ptr<Instance> instance_;
  DeviceCaps caps_;
  size_t device_index_ = 0;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  VkCommandPool command_pool_ = VK_NULL_HANDLE;
  VkPipelineCache pipeline_cache_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  std::unique_ptr<Allocator> allocator_;
  std::map<std::string, std::unique_ptr<Kernel>> kernels_;
  std::vector<bool> enabled_features_;
  KernelOptions kernel_options_;
  std::function<void(const KernelSpec&)> kernel_observer_;
};

}  // namespace vge

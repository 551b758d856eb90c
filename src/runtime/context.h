#pragma once
// One Vulkan device ready for compute: instance (+ validation when asked),
// the chosen physical device and its capabilities, a compute queue, the
// memory allocator and the kernel (pipeline) cache. Everything else in the
// engine takes a Context&.
#include <vulkan/vulkan.h>

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "runtime/device_caps.h"
#include "runtime/instance.h"
#include "runtime/kernel_options.h"
#include "runtime/memory.h"
#include "runtime/pipeline.h"
#include "runtime/submit.h"

namespace vge {

struct ContextOptions {
  bool validation = validation_requested();  // VGGT_EDGE_VALIDATE=1
  std::string device;                        // default: VGGT_EDGE_DEVICE, else automatic
  KernelOptions kernels = KernelOptions::from_environment();  // VGGT_EDGE_GEMM_KERNEL, ... (read once)
  // Seconds one submission may take (0: forever); none: default_fence_timeout_s(device).
  std::optional<double> fence_timeout_s = fence_timeout_from_environment();  // VGGT_EDGE_FENCE_TIMEOUT_S
  // Synchronization validation (hazards between dispatches, copies and submissions) on top of the
  // core checks; needs `validation`. VGGT_EDGE_VALIDATE_SYNC=1.
  bool sync_validation = sync_validation_requested();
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

  // Records with `fn`, submits once and waits (used for staging copies). The command buffer is
  // freed on every path, also when `fn` or the submission throws.
  template <class Fn>
  void submit_now(Fn&& fn) {
    VkCommandBuffer cb = begin_one_shot();
    try {
      fn(cb);
    } catch (...) {
      free_one_shot(cb);
      throw;
    }
    end_one_shot(cb);
  }

  // Submits `cb` (ended) and waits for `fence` (reset here) with the fence timeout. Throws
  // vge::Error when the submission fails (nothing ran: the caller may reset and reuse `cb`), and
  // DeviceTimeout when the device does not finish or is lost (`what` names the work); the context
  // then refuses later submissions, since unfinished work may still use its memory.
  void submit_and_wait(VkCommandBuffer cb, VkFence fence, const std::string& what);
  // The device timed out or was lost: nothing more can be submitted.
  bool device_lost() const { return !lost_.empty(); }
  double fence_timeout_s() const { return fence_timeout_s_; }
  // Test hook (runtime/submit.h): makes the next submissions fail or time out.
  void inject_for_testing(const SubmitFaults& faults) { faults_ = faults; }

 private:
  VkCommandBuffer begin_one_shot();
  void end_one_shot(VkCommandBuffer cb);
  void free_one_shot(VkCommandBuffer cb) noexcept;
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
  double fence_timeout_s_ = 0;
  std::string lost_;  // why the device is unusable (empty: it is fine)
  SubmitFaults faults_;
};

}  // namespace vge

#pragma once
// Records many dispatches into one command buffer and submits them at once
// (lavapipe: ~16 µs per dispatch, 20-45 µs per submit; batching matters).
// Between dependent dispatches it puts a full compute->compute barrier (and one at the start
// of every recording, after earlier submissions and copies), and it writes a GPU timestamp
// around each dispatch: the profiler's raw data.
#include <vulkan/vulkan.h>

#include <array>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <string>
#include <vector>

#include "runtime/memory.h"
#include "runtime/pipeline.h"
#include "runtime/tensor.h"

namespace vge {

class Context;

struct Binding {
  BufferSpan span;
  VkFormat texel_format = VK_FORMAT_UNDEFINED;  // for BindingKind::UniformTexel

  Binding(const BufferSpan& s) : span(s) {}  // NOLINT: a span binds as a storage buffer
  Binding(const BufferSpan& s, VkFormat f) : span(s), texel_format(f) {}
};

// Bytes of one texel of the formats the kernels bind as texel buffers.
uint64_t texel_format_bytes(VkFormat f);

struct Groups {
  uint32_t x = 1, y = 1, z = 1;
};

// What a dispatch is, for the profiler: name + shape label, work done.
struct DispatchInfo {
  std::string op;     // "gemm", "layernorm", ...
  std::string shape;  // "1374x3072x1024"
  double flops = 0;
  double bytes = 0;
};

struct DispatchRecord {
  DispatchInfo info;
  Groups groups;
  double gpu_us = -1;        // from timestamps after run(); -1 when unavailable
  double gpu_begin_us = -1;  // device clock (µs, arbitrary epoch): places dispatches on a timeline
  double gpu_end_us = -1;
  double host_submit_us = 0; // host steady clock (µs) when its submission started: aligns host and GPU tracks
};

// Lifetimes: the recorder holds every buffer a recorded dispatch binds until run() has finished
// (or the recorder is destroyed), so a tensor may be freed as soon as its last dispatch is
// recorded: its memory is neither freed nor handed out again while queued work may use it.
// Binding a view of an already freed (or released, empty) tensor is an Error.
// Errors: when run() throws, the recorded work is dropped and the recorder is empty and reusable
// (after a DeviceTimeout the device is unusable: see Context::submit_and_wait).
class Recorder {
 public:
  explicit Recorder(Context& ctx, bool timestamps = true);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  template <class Push>
  void dispatch(const Kernel& k, std::initializer_list<Binding> bindings, const Push& push,
                Groups groups, DispatchInfo info = {}) {
    dispatch_raw(k, bindings, &push, sizeof(Push), groups, std::move(info));
  }
  void dispatch_raw(const Kernel& k, std::initializer_list<Binding> bindings, const void* push,
                    uint32_t push_size, Groups groups, DispatchInfo info);

  // Keeps a scratch tensor alive until the next run() has finished (op-internal
  // temporaries such as im2col columns), then frees it.
  void hold(Tensor&& t) { held_.push_back(std::move(t)); }

  // Submit everything recorded, wait, read timestamps. The recorder is then empty
  // and can record again; records() keeps the last run's dispatches.
  void run();

  Context& ctx() const { return ctx_; }
  size_t pending() const { return pending_.size(); }
  // Memory-only mode: dispatches are checked and recorded but never executed (no command
  // buffer, no submit), while every tensor is still allocated and freed exactly as in a real
  // run. Measures the peak device memory of a workload in seconds; results are meaningless.
  void set_memory_only(bool on) { memory_only_ = on; }
  bool memory_only() const { return memory_only_; }
  // Profiling: when on, every run() appends its records to history() (across runs).
  void keep_history(bool on) { keep_history_ = on; }
  const std::vector<DispatchRecord>& history() const { return history_; }
  void clear_history() { history_.clear(); }
  const std::vector<DispatchRecord>& records() const { return done_; }
  // First-timestamp to last-timestamp of the last run, in µs (-1 without timestamps).
  double gpu_span_us() const { return span_us_; }

 private:
  void begin();
  // After a failed run(): forgets the recorded work, resets the command buffer, frees transients.
  void abandon() noexcept;
  void read_timestamps();  // into pending_, after the fence
  // The allocation behind binding i, held until run(); refuses freed and empty views.
  void hold_binding(const Kernel& k, uint32_t i, const Binding& b);
  VkDescriptorSet allocate_set(VkDescriptorSetLayout layout);
  void new_pool();
  // in_destructor: failures are logged instead of thrown.
  void release_transients(bool in_destructor = false);
  void check_binding(const Kernel& k, uint32_t i, const Binding& b) const;

  Context& ctx_;
  bool timestamps_ = false;
  VkCommandBuffer cb_ = VK_NULL_HANDLE;
  bool recording_ = false;
  std::vector<VkDescriptorPool> pools_;
  size_t pool_in_use_ = 0;
  std::vector<VkBufferView> views_;
  std::vector<VkQueryPool> query_pools_;
  uint32_t queries_used_ = 0;
  std::vector<DispatchRecord> pending_;
  std::vector<DispatchRecord> done_;
  double span_us_ = -1;
  VkFence fence_ = VK_NULL_HANDLE;
  std::vector<Tensor> held_;
  std::vector<std::shared_ptr<Allocation>> bound_;  // what recorded dispatches bind (see Lifetimes)
  bool keep_history_ = false;
  bool memory_only_ = false;
  std::vector<DispatchRecord> history_;
};

}  // namespace vge

#pragma once
// Device memory in a few large blocks, sub-allocated: tensors under 16 MiB share
// 64 MiB blocks; bigger ones get a dedicated block, returned to the driver when
// freed (see the Allocator constructor for why), so live allocations stay far
// below maxMemoryAllocationCount (checked). Each block carries one VkBuffer over
// its whole range, so a tensor is (block buffer, offset, size). On UMA devices (integrated GPUs,
// lavapipe) blocks are host-visible and persistently mapped: the host writes
// tensors directly; elsewhere (or with VGGT_EDGE_FORCE_STAGING=1)
// Context::upload/download go through staging.
#include <vulkan/vulkan.h>

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "runtime/device_caps.h"

namespace vge {

class Allocator;

// One live sub-allocation: its range goes back to the allocator when the last owner lets go.
// Owned by the Buffer it was handed out as, and by every Recorder that bound it in a dispatch
// until that recorder's run() completes (what makes "freed while recorded" safe, not a hazard).
class Allocation {
 public:
  Allocation(const Allocation&) = delete;
  Allocation& operator=(const Allocation&) = delete;
  ~Allocation();
  const std::string& name() const { return name_; }

 private:
  friend class Allocator;
  Allocation(Allocator* owner, uint32_t block, VkDeviceSize offset, VkDeviceSize reserved, std::string name)
      : owner_(owner), block_(block), offset_(offset), reserved_(reserved), name_(std::move(name)) {}
  Allocator* owner_;  // null once the allocator is gone (~Allocator with live buffers)
  uint32_t block_;
  VkDeviceSize offset_, reserved_;
  std::string name_;
  Allocation* prev_ = nullptr;  // the allocator's list of live allocations
  Allocation* next_ = nullptr;
};

// Every allocation ends at least this many bytes before the next one (or its block's end), so a
// texel view may reach this far past a tensor's last byte (Recorder::dispatch: llvmpipe's shader
// variant key, see there). Shaders never read it: their indices stay inside their tensors.
inline constexpr VkDeviceSize kTexelViewSlack = 256;

// A non-owning view of a buffer range: what a descriptor binds.
struct BufferSpan {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceSize offset = 0;
  VkDeviceSize size = 0;
  std::byte* host = nullptr;  // mapped address of `offset`, or null when not host-visible
  // The allocation the range lies in (empty for buffers the allocator did not hand out). Weak: a
  // view never keeps memory alive; the recorder locks it to hold what it binds until run(), and
  // refuses a view whose buffer is already freed.
  std::weak_ptr<Allocation> allocation;

  BufferSpan sub(VkDeviceSize off, VkDeviceSize bytes) const;
};

// An owning sub-allocation; move-only. Its range returns to the allocator when it is reset and
// no recorder holds it any more (Allocation).
class Buffer {
 public:
  Buffer() = default;
  ~Buffer() { reset(); }
  Buffer(Buffer&& o) noexcept { *this = std::move(o); }
  Buffer& operator=(Buffer&& o) noexcept;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;

  explicit operator bool() const { return allocation_ != nullptr; }
  VkDeviceSize size() const { return size_; }
  BufferSpan span() const { return span_; }
  BufferSpan span(VkDeviceSize off, VkDeviceSize bytes) const { return span_.sub(off, bytes); }
  std::byte* host() const { return span_.host; }
  void reset();

 private:
  friend class Allocator;
  std::shared_ptr<Allocation> allocation_;
  VkDeviceSize size_ = 0;  // requested bytes
  BufferSpan span_;
};

struct MemoryStats {
  uint64_t in_use = 0;       // bytes handed out to live buffers
  uint64_t peak_in_use = 0;  // maximum of in_use since creation / reset_peak()
  uint64_t window_peak = 0;  // maximum of in_use since begin_window() (leaves peak_in_use alone)
  uint64_t reserved = 0;     // bytes of VkDeviceMemory currently allocated
  uint64_t peak_reserved = 0;
  uint64_t budget = 0;       // what we allow ourselves to reserve
  uint64_t retained = 0;     // bytes of empty allocations kept for reuse (not in `reserved`; given back first when the budget needs them)
  size_t blocks = 0;         // live VkDeviceMemory allocations, retained ones included
};

class Allocator {
 public:
  Allocator(VkDevice device, VkPhysicalDevice pd, const DeviceCaps& caps);
  ~Allocator();
  Allocator(const Allocator&) = delete;
  Allocator& operator=(const Allocator&) = delete;

  // `what` names the tensor in error messages ("device out of memory ... for <what>").
  Buffer allocate(VkDeviceSize bytes, const std::string& what);

  bool host_visible() const { return host_visible_; }
  VkDeviceSize alignment() const { return alignment_; }
  VkDeviceSize block_size() const { return block_size_; }
  const MemoryStats& stats() const { return stats_; }
  void reset_peak() { stats_.peak_in_use = stats_.in_use; stats_.peak_reserved = stats_.reserved; }
  // Starts a measurement window: how much one piece of work needs at most (stats().window_peak).
  void begin_window() { stats_.window_peak = stats_.in_use; }
  // Buffers (or recorders holding them) alive now.
  size_t live_allocations() const { return live_count_; }

  // Every buffer must be freed before its allocator (its Context) goes: the destructor names the
  // ones still alive on stderr and counts them here; with VGGT_EDGE_VALIDATE=1 (debug runs, the
  // tests) it then aborts. Their later release does nothing (the device memory is gone).
  static size_t live_at_destruction();

 private:
  friend class Allocation;
  struct Block {
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceSize size = 0;
    std::byte* mapped = nullptr;
    std::map<VkDeviceSize, VkDeviceSize> free;  // offset -> size, coalesced
    VkDeviceSize used = 0;
  };
  uint32_t create_block(VkDeviceSize bytes, const std::string& what);
  uint32_t place_block(std::unique_ptr<Block> b);
  void destroy_block(Block& b);
  void drop_retained(VkDeviceSize keep_at_most);
  void release(Allocation& a);

  VkDevice device_;
  VkDeviceSize alignment_ = 256;
  VkDeviceSize block_size_ = 64ull << 20;
  VkDeviceSize dedicated_from_ = 16ull << 20;
  VkDeviceSize max_allocation_ = 0;
  uint64_t max_allocations_ = 4096;  // maxMemoryAllocationCount
  VkBufferUsageFlags usage_ = 0;
  uint32_t memory_type_ = UINT32_MAX;
  bool host_visible_ = false;
  std::vector<std::unique_ptr<Block>> blocks_;  // null entries are destroyed blocks
  // Empty allocations kept for reuse, oldest first, at most retain_limit_ bytes (see release()).
  std::vector<std::unique_ptr<Block>> retained_;
  VkDeviceSize retain_limit_ = 0;
  MemoryStats stats_;
  Allocation* live_ = nullptr;  // head of the live allocations' list
  size_t live_count_ = 0;
};

std::string format_bytes(uint64_t bytes);

// True when VGGT_EDGE_FORCE_STAGING is set to a non-empty value other than "0": the
// allocator then never maps its blocks and host copies are staged, even on UMA devices.
bool force_staging_requested();

}  // namespace vge

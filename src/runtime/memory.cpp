#include "runtime/memory.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "runtime/instance.h"  // validation_requested
#include "runtime/vk_check.h"

namespace vge {

std::string format_bytes(uint64_t bytes) {
  char buf[64];
  if (bytes >= (1ull << 30))
    std::snprintf(buf, sizeof buf, "%.2f GiB", bytes / double(1ull << 30));
  else
    std::snprintf(buf, sizeof buf, "%.1f MiB", bytes / double(1ull << 20));
  return buf;
}

BufferSpan BufferSpan::sub(VkDeviceSize off, VkDeviceSize bytes) const {
  if (off > size || bytes > size - off)
    throw Error("buffer sub-range [" + std::to_string(off) + ", +" + std::to_string(bytes) +
                ") outside a buffer of " + std::to_string(size) + " bytes");
  BufferSpan s = *this;
  s.offset += off;
  s.size = bytes;
  if (s.host) s.host += off;
  return s;
}

Buffer& Buffer::operator=(Buffer&& o) noexcept {
  if (this != &o) {
    reset();
    allocation_ = std::move(o.allocation_);
    size_ = o.size_;
    span_ = std::move(o.span_);
    o.allocation_.reset();
    o.span_ = {};
  }
  return *this;
}

void Buffer::reset() {
  // The range goes back when the last holder (this buffer, or a recorder that bound it) lets go.
  allocation_.reset();
  span_ = {};
}

Allocation::~Allocation() {
  if (owner_) owner_->release(*this);
}

namespace {
std::atomic<size_t> g_live_at_destruction{0};
}  // namespace

size_t Allocator::live_at_destruction() { return g_live_at_destruction.load(); }

bool force_staging_requested() {
  const char* v = std::getenv("VGGT_EDGE_FORCE_STAGING");
  return v && *v && std::strcmp(v, "0") != 0;
}

namespace {
VkDeviceSize align_up(VkDeviceSize v, VkDeviceSize a) { return (v + a - 1) / a * a; }
}  // namespace

Allocator::Allocator(VkDevice device, VkPhysicalDevice pd, const DeviceCaps& caps)
    : device_(device) {
  alignment_ = std::max<VkDeviceSize>({256, caps.min_storage_buffer_offset_alignment,
                                       caps.min_texel_buffer_offset_alignment});
  max_allocation_ = caps.max_memory_allocation_size ? caps.max_memory_allocation_size
                                                    : (VkDeviceSize(1) << 30);
  // Small tensors share 64 MiB blocks; tensors of 16 MiB or more get their own
  // allocation, returned to the driver when freed: with weights streamed block by
  // block, shared big blocks would otherwise stay pinned by a few small survivors.
  block_size_ = std::min<VkDeviceSize>(64ull << 20, max_allocation_);
  max_allocations_ = caps.max_memory_allocation_count;
  dedicated_from_ = block_size_ / 4;
  stats_.budget = caps.device_local_bytes;
  if (const char* env = std::getenv("VGGT_EDGE_MEMORY_BUDGET_MB"))  // testing / sharing a GPU
    stats_.budget = std::strtoull(env, nullptr, 10) << 20;
  usage_ = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT |
           VK_BUFFER_USAGE_STORAGE_TEXEL_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
           VK_BUFFER_USAGE_TRANSFER_DST_BIT;

  // The memory type: host-visible + coherent device-local on UMA, device-local otherwise.
  VkBufferCreateInfo probe{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  probe.size = 4096;
  probe.usage = usage_;
  VkBuffer tmp;
  VGE_VK_CHECK(vkCreateBuffer(device_, &probe, nullptr, &tmp));
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(device_, tmp, &req);
  vkDestroyBuffer(device_, tmp, nullptr);
  alignment_ = std::max(alignment_, req.alignment);

  VkPhysicalDeviceMemoryProperties mem;
  vkGetPhysicalDeviceMemoryProperties(pd, &mem);
  const VkMemoryPropertyFlags mapped = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  auto find = [&](VkMemoryPropertyFlags want) -> uint32_t {
    for (uint32_t i = 0; i < mem.memoryTypeCount; ++i)
      if ((req.memoryTypeBits & (1u << i)) && (mem.memoryTypes[i].propertyFlags & want) == want)
        return i;
    return UINT32_MAX;
  };
  if (caps.uma) memory_type_ = find(VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT | mapped);
  host_visible_ = memory_type_ != UINT32_MAX;
  if (!host_visible_) memory_type_ = find(VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
  if (memory_type_ == UINT32_MAX) memory_type_ = find(0);
  if (memory_type_ == UINT32_MAX) throw Error("no Vulkan memory type can hold storage buffers");
  if (!host_visible_) host_visible_ = (mem.memoryTypes[memory_type_].propertyFlags & mapped) == mapped;
  // VGGT_EDGE_FORCE_STAGING=1: blocks are not mapped, so every host copy goes through
  // Context's staging path as on a discrete GPU (how that path is tested on lavapipe).
  if (force_staging_requested()) host_visible_ = false;
  const uint32_t heap = mem.memoryTypes[memory_type_].heapIndex;
  if (!std::getenv("VGGT_EDGE_MEMORY_BUDGET_MB")) stats_.budget = mem.memoryHeaps[heap].size;
  retain_limit_ = std::min<VkDeviceSize>(256ull << 20, stats_.budget / 8);  // release() says why
  // Shared blocks are not a power of two either (create_block says why).
  if ((block_size_ & (block_size_ - 1)) == 0 && block_size_ + alignment_ <= max_allocation_) block_size_ += alignment_;
}

Allocator::~Allocator() {
  if (live_count_) {
    // A buffer outliving its Context would free into a destroyed allocator (use after free) or
    // bind freed device memory: a lifetime bug in the caller, named here with what is left.
    std::string names;
    int shown = 0;
    for (Allocation* a = live_; a; a = a->next_)
      if (shown++ < 8) names += (names.empty() ? "" : ", ") + a->name_;
    if (live_count_ > 8) names += ", ...";
    std::fprintf(stderr, "vggt-edge: error: the device memory allocator is destroyed with %zu live buffer(s) (%s, "
                 "%s in use): free every tensor before its Context\n", live_count_, names.c_str(),
                 format_bytes(stats_.in_use).c_str());
    g_live_at_destruction.fetch_add(live_count_);
    if (validation_requested()) std::abort();  // debug runs and the tests fail loudly
    for (Allocation* a = live_; a; a = a->next_) a->owner_ = nullptr;  // their release is now a no-op
  }
  for (auto& b : blocks_)
    if (b) destroy_block(*b);
  drop_retained(0);
}

void Allocator::drop_retained(VkDeviceSize keep_at_most) {
  size_t drop = 0;
  while (drop < retained_.size() && stats_.retained > keep_at_most) {
    Block& b = *retained_[drop++];
    stats_.retained -= b.size;
    stats_.reserved += b.size;  // destroy_block takes it off again
    destroy_block(b);
  }
  retained_.erase(retained_.begin(), retained_.begin() + ptrdiff_t(drop));
}

void Allocator::destroy_block(Block& b) {
  if (b.buffer) vkDestroyBuffer(device_, b.buffer, nullptr);
  if (b.memory) vkFreeMemory(device_, b.memory, nullptr);
  stats_.reserved -= b.size;
  --stats_.blocks;
  b = Block{};
}

uint32_t Allocator::create_block(VkDeviceSize bytes, const std::string& what) {
  if (bytes > max_allocation_)
    throw OutOfDeviceMemory("device out of memory: " + what + " needs " + format_bytes(bytes) +
                            " in one range, more than the device's maxMemoryAllocationSize of " +
                            format_bytes(max_allocation_));
  // Never a power of two: llvmpipe keys compiled shaders on whether the buffer under a texel
  // view has a power-of-two size, so 64 MiB blocks beside odd-sized dedicated ones would compile
  // every pipeline twice per texel binding (Recorder::dispatch says more).
  if ((bytes & (bytes - 1)) == 0 && bytes + alignment_ <= max_allocation_) bytes += alignment_;
  // An empty allocation of this size kept by release() is handed out again, its pages warm.
  for (size_t i = 0; i < retained_.size(); ++i)
    if (retained_[i]->size == bytes) {
      std::unique_ptr<Block> b = std::move(retained_[i]);
      retained_.erase(retained_.begin() + ptrdiff_t(i));
      stats_.retained -= bytes;
      b->free.clear();
      b->free.emplace(0, bytes);
      b->used = 0;
      stats_.reserved += bytes;
      stats_.peak_reserved = std::max(stats_.peak_reserved, stats_.reserved);
      return place_block(std::move(b));
    }
  if (stats_.reserved + stats_.retained + bytes > stats_.budget) drop_retained(0);  // kept ones go first
  if (stats_.reserved + bytes > stats_.budget)
    throw OutOfDeviceMemory("device out of memory: " + what + " needs " + format_bytes(bytes) +
                            " more, " + format_bytes(stats_.reserved) + " of the device's " +
                            format_bytes(stats_.budget) + " are already reserved (" +
                            format_bytes(stats_.in_use) +
                            " by live tensors); use fewer frames, a smaller image, or quantized weights");
  if (stats_.blocks >= max_allocations_) drop_retained(0);
  if (uint64_t(stats_.blocks) >= max_allocations_)
    throw OutOfDeviceMemory("device out of memory: " + what + " needs a new allocation, but " +
                            std::to_string(stats_.blocks) + " are live, the device's maxMemoryAllocationCount");
  auto b = std::make_unique<Block>();
  b->size = bytes;
  VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  ai.allocationSize = bytes;
  ai.memoryTypeIndex = memory_type_;
  VkResult r = vkAllocateMemory(device_, &ai, nullptr, &b->memory);
  if (r == VK_ERROR_OUT_OF_DEVICE_MEMORY || r == VK_ERROR_OUT_OF_HOST_MEMORY)
    throw OutOfDeviceMemory("device out of memory: the driver refused " + format_bytes(bytes) +
                            " for " + what + " (" + vk_result_name(r) + ", " +
                            format_bytes(stats_.reserved) + " already reserved)");
  VGE_VK_CHECK(r);
  VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  bi.size = bytes;
  bi.usage = usage_;
  r = vkCreateBuffer(device_, &bi, nullptr, &b->buffer);
  if (r != VK_SUCCESS) {
    vkFreeMemory(device_, b->memory, nullptr);
    vk_check(r, "vkCreateBuffer");
  }
  VGE_VK_CHECK(vkBindBufferMemory(device_, b->buffer, b->memory, 0));
  if (host_visible_) {
    void* p = nullptr;
    VGE_VK_CHECK(vkMapMemory(device_, b->memory, 0, VK_WHOLE_SIZE, 0, &p));
    b->mapped = static_cast<std::byte*>(p);
  }
  b->free.emplace(0, bytes);
  stats_.reserved += bytes;
  stats_.peak_reserved = std::max(stats_.peak_reserved, stats_.reserved);
  ++stats_.blocks;
  return place_block(std::move(b));
}

uint32_t Allocator::place_block(std::unique_ptr<Block> b) {
  for (uint32_t i = 0; i < blocks_.size(); ++i)
    if (!blocks_[i]) {
      blocks_[i] = std::move(b);
      return i;
    }
  blocks_.push_back(std::move(b));
  return static_cast<uint32_t>(blocks_.size() - 1);
}

Buffer Allocator::allocate(VkDeviceSize bytes, const std::string& what) {
  if (bytes == 0) bytes = 1;  // a zero-sized tensor still gets a valid, bindable range
  const VkDeviceSize need = align_up(bytes + kTexelViewSlack, alignment_);
  uint32_t block = UINT32_MAX;
  VkDeviceSize offset = 0;
  if (need >= dedicated_from_) {
    block = create_block(need, what);  // a dedicated allocation, freed with the tensor
  }
  for (uint32_t i = 0; i < blocks_.size() && block == UINT32_MAX; ++i) {
    if (blocks_[i] && blocks_[i]->size != block_size_) continue;  // others' dedicated allocations
    if (!blocks_[i]) continue;
    for (auto& [off, sz] : blocks_[i]->free)
      if (sz >= need) {
        block = i;
        offset = off;
        break;
      }
  }
  if (block == UINT32_MAX) {
    block = create_block(std::max(need, block_size_), what);
    offset = 0;
  }
  Block& b = *blocks_[block];
  auto it = b.free.find(offset);
  VkDeviceSize remaining = it->second - need;
  b.free.erase(it);
  if (remaining) b.free.emplace(offset + need, remaining);
  b.used += need;
  stats_.in_use += need;
  stats_.peak_in_use = std::max(stats_.peak_in_use, stats_.in_use);
  stats_.window_peak = std::max(stats_.window_peak, stats_.in_use);

  Buffer buf;
  // Not make_shared: the constructor is private to the allocator.
  buf.allocation_ = std::shared_ptr<Allocation>(new Allocation(this, block, offset, need, what));
  Allocation* a = buf.allocation_.get();
  a->next_ = live_;
  if (live_) live_->prev_ = a;
  live_ = a;
  ++live_count_;
  buf.size_ = bytes;
  buf.span_ = BufferSpan{b.buffer, offset, bytes, b.mapped ? b.mapped + offset : nullptr, buf.allocation_};
  return buf;
}

void Allocator::release(Allocation& a) {
  (a.prev_ ? a.prev_->next_ : live_) = a.next_;
  if (a.next_) a.next_->prev_ = a.prev_;
  --live_count_;
  const uint32_t block = a.block_;
  const VkDeviceSize offset = a.offset_, bytes = a.reserved_;
  Block& b = *blocks_[block];
  auto [it, inserted] = b.free.emplace(offset, bytes);
  (void)inserted;
  // Coalesce with the neighbours so large tensors find room again.
  if (auto next = std::next(it); next != b.free.end() && it->first + it->second == next->first) {
    it->second += next->second;
    b.free.erase(next);
  }
  if (it != b.free.begin()) {
    auto prev = std::prev(it);
    if (prev->first + prev->second == it->first) {
      prev->second += it->second;
      b.free.erase(it);
    }
  }
  b.used -= bytes;
  stats_.in_use -= bytes;
  // Empty blocks go back to the driver, except the last retain_limit_ bytes of them: a streamed
  // model frees and allocates the same sizes module after module (the aggregator's 24 block pairs),
  // and a fresh allocation's pages fault in and are zeroed on first touch (packing weights into
  // fresh lavapipe memory ran at 1.4 GB/s on this machine, into reused memory at 9 GB/s). Kept
  // allocations are not counted as reserved, and are given back first when the budget needs them.
  if (b.used == 0) {
    if (b.size <= retain_limit_) {
      drop_retained(retain_limit_ - b.size);
      stats_.reserved -= b.size;
      stats_.retained += b.size;
      retained_.push_back(std::move(blocks_[block]));
    } else {
      destroy_block(b);
      blocks_[block].reset();
    }
  }
}

}  // namespace vge

#include "runtime/recorder.h"

#include <algorithm>
#include <chrono>

#include "runtime/context.h"
#include "runtime/vk_check.h"

namespace vge {

namespace {
constexpr uint32_t kSetsPerPool = 512;
constexpr uint32_t kQueriesPerPool = 2048;  // two per dispatch
}  // namespace

uint64_t texel_format_bytes(VkFormat f) {
  switch (f) {
    case VK_FORMAT_R32G32B32A32_SFLOAT: case VK_FORMAT_R32G32B32A32_UINT: case VK_FORMAT_R32G32B32A32_SINT: return 16;
    case VK_FORMAT_R16G16B16A16_SFLOAT: case VK_FORMAT_R32G32_SFLOAT: case VK_FORMAT_R32G32_UINT: return 8;
    case VK_FORMAT_R8_UINT: case VK_FORMAT_R8_SINT: return 1;
    case VK_FORMAT_R16_SFLOAT: case VK_FORMAT_R8G8_UINT: return 2;
    default: return 4;  // R32_*, R8G8B8A8_*, R16G16_*
  }
}


Recorder::Recorder(Context& ctx, bool timestamps) : ctx_(ctx) {
  timestamps_ = timestamps && ctx.caps().timestamps;
  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  ai.commandPool = ctx.command_pool();
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  VGE_VK_CHECK(vkAllocateCommandBuffers(ctx.device(), &ai, &cb_));
  VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  VGE_VK_CHECK(vkCreateFence(ctx.device(), &fi, nullptr, &fence_));
}

Recorder::~Recorder() {
  VkDevice d = ctx_.device();
  // A destructor cannot throw: failures are logged.
  if (recording_) VGE_VK_CHECK_NOTHROW(vkEndCommandBuffer(cb_));
  held_.clear();
  bound_.clear();
  release_transients(true);
  for (auto p : pools_) vkDestroyDescriptorPool(d, p, nullptr);
  for (auto q : query_pools_) vkDestroyQueryPool(d, q, nullptr);
  vkDestroyFence(d, fence_, nullptr);
  vkFreeCommandBuffers(d, ctx_.command_pool(), 1, &cb_);
}

void Recorder::new_pool() {
  VkDescriptorPoolSize sizes[] = {
      {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, kSetsPerPool * 8},
      {VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, kSetsPerPool * 4},
  };
  VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  pi.maxSets = kSetsPerPool;
  pi.poolSizeCount = 2;
  pi.pPoolSizes = sizes;
  VkDescriptorPool pool;
  VGE_VK_CHECK(vkCreateDescriptorPool(ctx_.device(), &pi, nullptr, &pool));
  pools_.push_back(pool);
}

VkDescriptorSet Recorder::allocate_set(VkDescriptorSetLayout layout) {
  for (;;) {
    if (pool_in_use_ == pools_.size()) new_pool();
    VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    ai.descriptorPool = pools_[pool_in_use_];
    ai.descriptorSetCount = 1;
    ai.pSetLayouts = &layout;
    VkDescriptorSet set;
    VkResult r = vkAllocateDescriptorSets(ctx_.device(), &ai, &set);
    if (r == VK_SUCCESS) return set;
    if (r != VK_ERROR_OUT_OF_POOL_MEMORY && r != VK_ERROR_FRAGMENTED_POOL)
      vk_check(r, "vkAllocateDescriptorSets");
    ++pool_in_use_;  // this pool is full: move on to the next (new) one
  }
}

void Recorder::begin() {
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  VGE_VK_CHECK(vkBeginCommandBuffer(cb_, &bi));
  recording_ = true;
  // Why: a fence wait makes earlier submissions' writes visible to the host, not to this
  // submission's shaders; only a barrier in this command buffer, whose first scope reaches back
  // through submission order, does (earlier runs' dispatches, staging copies, host writes -> our
  // dispatches' reads and writes, and the WAR/WAW order of our writes after their accesses).
  VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_HOST_WRITE_BIT;
  mb.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT |
                     VK_ACCESS_TRANSFER_WRITE_BIT;
  vkCmdPipelineBarrier(cb_,
                       VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_HOST_BIT,
                       VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 1, &mb, 0, nullptr, 0,
                       nullptr);
}

void Recorder::hold_binding(const Kernel& k, uint32_t i, const Binding& b) {
  const BufferSpan& s = b.span;
  if (s.buffer == VK_NULL_HANDLE)
    throw Error("kernel " + k.spec.shader + ": binding " + std::to_string(i) +
                " has no buffer (an empty or released tensor)");
  // An empty weak_ptr (a buffer the allocator did not hand out) is not held; an expired one is
  // a view of a freed tensor, whose memory may already belong to another.
  const std::weak_ptr<Allocation> none;
  const bool owned = s.allocation.owner_before(none) || none.owner_before(s.allocation);
  if (!owned) return;
  std::shared_ptr<Allocation> a = s.allocation.lock();
  if (!a)
    throw Error("kernel " + k.spec.shader + ": binding " + std::to_string(i) +
                " is a view of a tensor that was already freed");
  if (bound_.empty() || bound_.back() != a) bound_.push_back(std::move(a));
}

void Recorder::dispatch_raw(const Kernel& k, std::initializer_list<Binding> bindings,
                            const void* push, uint32_t push_size, Groups g, DispatchInfo info) {
  const auto& caps = ctx_.caps();
  if (bindings.size() != k.spec.bindings.size())
    throw Error("kernel " + k.spec.shader + " takes " + std::to_string(k.spec.bindings.size()) +
                " bindings, got " + std::to_string(bindings.size()));
  if (push_size != k.spec.push_size)
    throw Error("kernel " + k.spec.shader + ": push constants of " + std::to_string(push_size) +
                " bytes, the kernel declares " + std::to_string(k.spec.push_size));
  if (g.x == 0 || g.y == 0 || g.z == 0) return;  // nothing to do (empty tensor)
  if (g.x > caps.max_workgroup_count[0] || g.y > caps.max_workgroup_count[1] ||
      g.z > caps.max_workgroup_count[2])
    throw Error("kernel " + k.spec.shader + ": dispatch of " + std::to_string(g.x) + "x" +
                std::to_string(g.y) + "x" + std::to_string(g.z) +
                " workgroups exceeds the device's maxComputeWorkGroupCount");
  if (memory_only_) {
    uint32_t i = 0;
    for (const Binding& b : bindings) {
      check_binding(k, i, b);
      hold_binding(k, i++, b);  // as in a real run: the same memory stays allocated as long
    }
    if (info.op.empty()) info.op = k.spec.shader;
    pending_.push_back(DispatchRecord{std::move(info), g, -1});
    return;
  }
  if (!recording_) begin();

  VkDescriptorSet set = allocate_set(k.set_layout);
  std::vector<VkDescriptorBufferInfo> infos(bindings.size());
  std::vector<VkBufferView> views(bindings.size(), VK_NULL_HANDLE);
  std::vector<VkWriteDescriptorSet> writes(bindings.size());
  uint32_t i = 0;
  for (const Binding& b : bindings) {
    check_binding(k, i, b);
    hold_binding(k, i, b);
    auto& w = writes[i];
    w.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
    w.dstSet = set;
    w.dstBinding = i;
    w.descriptorCount = 1;
    if (k.spec.bindings[i] == BindingKind::Storage) {
      infos[i] = {b.span.buffer, b.span.offset, b.span.size};
      w.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
      w.pBufferInfo = &infos[i];
    } else {
      if (b.texel_format == VK_FORMAT_UNDEFINED)
        throw Error("kernel " + k.spec.shader + ": texel binding " + std::to_string(i) + " without a format");
      VkBufferViewCreateInfo vi{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
      vi.buffer = b.span.buffer;
      vi.format = b.texel_format;
      vi.offset = b.span.offset;
      vi.range = b.span.size;
      // llvmpipe (Mesa) compiles a shader once per combination of static sampler state of its
      // texel views, and for buffer views part of that state is bits 8..15 of the byte range
      // (`u.tex.last_level`, a union with `u.buf.size`): views of every size would compile each
      // pipeline up to twice per texel binding, 10-20 s apiece for the big GEMM tiles. Keeping
      // those bits non-zero makes it once. The allocator leaves kTexelViewSlack bytes after
      // every tensor, so the longer view stays inside the buffer; shaders never index into it.
      if (((vi.range >> 8) & 0xff) == 0 &&
          (vi.range + kTexelViewSlack) / texel_format_bytes(b.texel_format) <= ctx_.caps().max_texel_buffer_elements)
        vi.range += kTexelViewSlack;
      VGE_VK_CHECK(vkCreateBufferView(ctx_.device(), &vi, nullptr, &views[i]));
      views_.push_back(views[i]);
      w.descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
      w.pTexelBufferView = &views[i];
    }
    ++i;
  }
  vkUpdateDescriptorSets(ctx_.device(), static_cast<uint32_t>(writes.size()), writes.data(), 0, nullptr);

  if (!pending_.empty()) {
    // Why: the next dispatch may read what the previous one wrote (RAW) or overwrite
    // what it read (WAR). A full compute->compute barrier is simple and correct.
    VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_SHADER_READ_BIT;
    mb.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT;
    vkCmdPipelineBarrier(cb_, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                         0, 1, &mb, 0, nullptr, 0, nullptr);
  }

  VkQueryPool qp = VK_NULL_HANDLE;
  uint32_t q = 0;
  if (timestamps_) {
    const uint32_t pool_idx = queries_used_ / kQueriesPerPool;
    if (pool_idx == query_pools_.size()) {
      VkQueryPoolCreateInfo qi{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
      qi.queryType = VK_QUERY_TYPE_TIMESTAMP;
      qi.queryCount = kQueriesPerPool;
      VkQueryPool pool;
      VGE_VK_CHECK(vkCreateQueryPool(ctx_.device(), &qi, nullptr, &pool));
      query_pools_.push_back(pool);
    }
    qp = query_pools_[pool_idx];
    q = queries_used_ % kQueriesPerPool;
    if (q == 0) vkCmdResetQueryPool(cb_, qp, 0, kQueriesPerPool);
    // Why COMPUTE_SHADER, after the barrier: the write waits until every earlier command has
    // finished that stage, i.e. until the previous dispatch has drained. At TOP_OF_PIPE it is
    // written as soon as this dispatch is parsed, so on a GPU it would count the previous
    // dispatch's tail (the barrier does not hold TOP_OF_PIPE back) as this one's time.
    vkCmdWriteTimestamp(cb_, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, qp, q);
  }
  vkCmdBindPipeline(cb_, VK_PIPELINE_BIND_POINT_COMPUTE, k.pipeline);
  vkCmdBindDescriptorSets(cb_, VK_PIPELINE_BIND_POINT_COMPUTE, k.layout, 0, 1, &set, 0, nullptr);
  if (push_size) vkCmdPushConstants(cb_, k.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, push_size, push);
  vkCmdDispatch(cb_, g.x, g.y, g.z);
  if (timestamps_) {
    vkCmdWriteTimestamp(cb_, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, qp, q + 1);
    queries_used_ += 2;
  }
  if (info.op.empty()) info.op = k.spec.shader;
  pending_.push_back(DispatchRecord{std::move(info), g, -1});
}

void Recorder::check_binding(const Kernel& k, uint32_t i, const Binding& b) const {
  const auto& caps = ctx_.caps();
  const bool storage = k.spec.bindings[i] == BindingKind::Storage;
  if (storage && b.span.size > caps.max_storage_buffer_range)
    throw Error("kernel " + k.spec.shader + ": binding " + std::to_string(i) + " of " +
                format_bytes(b.span.size) + " exceeds maxStorageBufferRange (" +
                format_bytes(caps.max_storage_buffer_range) + "); the op must split it");
  // Texel buffers are limited in elements, not bytes: how big reads reach past 128 MiB.
  if (!storage && b.span.size / texel_format_bytes(b.texel_format) > caps.max_texel_buffer_elements)
    throw Error("kernel " + k.spec.shader + ": texel binding " + std::to_string(i) + " of " +
                format_bytes(b.span.size) + " exceeds maxTexelBufferElements (" +
                std::to_string(caps.max_texel_buffer_elements) + ")");
}

void Recorder::abandon() noexcept {
  recording_ = false;
  // Nothing ran when the submission failed: the command buffer can be reset. After a timeout it
  // may still be executing: left alone (the device is unusable anyway, Context::submit_and_wait).
  if (!ctx_.device_lost()) {
    VGE_VK_CHECK_NOTHROW(vkResetCommandBuffer(cb_, 0));
    release_transients(true);
  }
  queries_used_ = 0;
  pending_.clear();
  done_.clear();
  span_us_ = -1;
  held_.clear();
  bound_.clear();
}

void Recorder::release_transients(bool in_destructor) {
  for (auto v : views_) vkDestroyBufferView(ctx_.device(), v, nullptr);
  views_.clear();
  pool_in_use_ = 0;
  for (auto p : pools_) {
    if (in_destructor)
      VGE_VK_CHECK_NOTHROW(vkResetDescriptorPool(ctx_.device(), p, 0));
    else
      VGE_VK_CHECK(vkResetDescriptorPool(ctx_.device(), p, 0));
  }
}

void Recorder::run() {
  if (memory_only_) {  // nothing was recorded into the command buffer: only the bookkeeping
    held_.clear();
    bound_.clear();
    span_us_ = -1;
    if (keep_history_) history_.insert(history_.end(), pending_.begin(), pending_.end());
    done_ = std::move(pending_);
    pending_.clear();
    return;
  }
  if (!recording_) {
    held_.clear();
    bound_.clear();
    done_.clear();
    span_us_ = -1;
    return;
  }
  // Why: results are read by the host after the fence.
  VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
  mb.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
  vkCmdPipelineBarrier(cb_, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1,
                       &mb, 0, nullptr, 0, nullptr);
  recording_ = false;
  double submit_us = 0;
  try {
    VGE_VK_CHECK(vkEndCommandBuffer(cb_));
    submit_us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now().time_since_epoch()).count();
    const std::string what = "a submission of " + std::to_string(pending_.size()) + " dispatches (" +
                             pending_.front().info.op + " " + pending_.front().info.shape + " ... " +
                             pending_.back().info.op + " " + pending_.back().info.shape + ")";
    ctx_.submit_and_wait(cb_, fence_, what);
    read_timestamps();
  } catch (...) {
    abandon();
    throw;
  }
  for (auto& r : pending_) r.host_submit_us = submit_us;
  queries_used_ = 0;
  release_transients();
  held_.clear();
  bound_.clear();  // the work is done: what it bound may go now
  if (keep_history_) history_.insert(history_.end(), pending_.begin(), pending_.end());
  done_ = std::move(pending_);
  pending_.clear();
}

void Recorder::read_timestamps() {
  span_us_ = -1;
  if (timestamps_ && queries_used_) {
    std::vector<uint64_t> ts(queries_used_);
    for (uint32_t base = 0; base < queries_used_; base += kQueriesPerPool) {
      const uint32_t n = std::min(kQueriesPerPool, queries_used_ - base);
      VGE_VK_CHECK(vkGetQueryPoolResults(ctx_.device(), query_pools_[base / kQueriesPerPool], 0, n,
                                         n * sizeof(uint64_t), ts.data() + base, sizeof(uint64_t),
                                         VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
    }
    const double period_us = ctx_.caps().timestamp_period_ns * 1e-3;
    const uint32_t bits = ctx_.caps().timestamp_valid_bits;
    const uint64_t mask = bits >= 64 ? ~0ull : ((1ull << bits) - 1);
    auto delta = [&](uint64_t a, uint64_t b) { return double((b - a) & mask) * period_us; };
    for (size_t i = 0; i < pending_.size(); ++i) {
      pending_[i].gpu_us = delta(ts[2 * i], ts[2 * i + 1]);
      pending_[i].gpu_begin_us = double(ts[2 * i] & mask) * period_us;
      pending_[i].gpu_end_us = double(ts[2 * i + 1] & mask) * period_us;
    }
    span_us_ = delta(ts.front(), ts.back());
  }
}

}  // namespace vge

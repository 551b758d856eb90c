// The sub-allocator: tensors share blocks, freed ranges coalesce, the budget is
// enforced with a clear out-of-memory error, and copies round-trip (directly on UMA, and
// through staging buffers with VGGT_EDGE_FORCE_STAGING=1, as on a discrete GPU).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <memory>

#include "ops/elementwise.h"
#include "runtime/vk_check.h"
#include "support/gpu_fixture.h"
#include "support/scoped_env.h"

namespace vge::test {
namespace {

TEST(Memory, SmallTensorsShareOneBlock) {
  Context& ctx = context();
  Allocator& a = ctx.allocator();
  const size_t blocks_before = a.stats().blocks;
  Buffer x = a.allocate(1000, "x"), y = a.allocate(3, "y"), z = a.allocate(4096, "z");
  EXPECT_EQ(x.span().buffer, y.span().buffer);
  EXPECT_EQ(y.span().buffer, z.span().buffer);
  EXPECT_LE(a.stats().blocks, blocks_before + 1);
  EXPECT_EQ(x.span().offset % a.alignment(), 0u);
  EXPECT_EQ(y.span().offset % a.alignment(), 0u);
  EXPECT_NE(x.span().offset, y.span().offset);
}

// llvmpipe compiles a pipeline once per static state of its texel views, part of which is whether
// the buffer under a view has a power-of-two size and bits 8..15 of the view's byte range
// (Recorder::dispatch). The allocator keeps the first constant (no block is a power of two) and
// leaves kTexelViewSlack bytes after every tensor so the recorder can keep the second non-zero.
TEST(Memory, KeepsTexelViewStateConstantForLlvmpipe) {
  Context& ctx = context();
  Allocator& a = ctx.allocator();
  auto pow2 = [](uint64_t v) { return v != 0 && (v & (v - 1)) == 0; };
  EXPECT_FALSE(pow2(a.block_size())) << a.block_size();
  const uint64_t before = a.stats().reserved;
  Buffer dedicated = a.allocate(32ull << 20, "dedicated");  // a power of two, past the shared-block size
  const uint64_t grown = a.stats().reserved - before;
  EXPECT_GE(grown, (32ull << 20) + kTexelViewSlack);
  EXPECT_FALSE(pow2(grown)) << grown;
  Buffer x = a.allocate(4096, "x"), y = a.allocate(4096, "y");
  ASSERT_EQ(x.span().buffer, y.span().buffer);
  const VkDeviceSize lo = std::min(x.span().offset, y.span().offset), hi = std::max(x.span().offset, y.span().offset);
  EXPECT_GE(hi - lo, 4096 + kTexelViewSlack);
}

TEST(Memory, FreedRangesCoalesceAndAreReused) {
  Context& ctx = context();
  Allocator& a = ctx.allocator();
  const uint64_t in_use = a.stats().in_use;
  Buffer keep = a.allocate(256, "keep");  // keeps the block alive
  VkDeviceSize first;
  {
    Buffer p = a.allocate(1 << 20, "p"), q = a.allocate(1 << 20, "q");
    first = p.span().offset;
  }
  // Both 1 MiB ranges were freed and merged: a 2 MiB request fits where p was.
  Buffer big = a.allocate(2 << 20, "big");
  EXPECT_EQ(big.span().offset, first);
  big.reset();
  keep.reset();
  EXPECT_EQ(a.stats().in_use, in_use);
}

// Streamed weights free and allocate the same sizes module after module: an emptied allocation is
// kept (up to a limit) and handed out again with its pages warm, outside `reserved`.
TEST(Memory, AnEmptiedAllocationIsKeptAndHandedOutAgain) {
  const ScopedEnv budget("VGGT_EDGE_MEMORY_BUDGET_MB", "400");  // keeps at most 400/8 = 50 MiB
  Context ctx;
  Allocator& a = ctx.allocator();
  const uint64_t reserved = a.stats().reserved;
  VkBuffer first;
  {
    Buffer w = a.allocate(20ull << 20, "streamed weight");  // dedicated (>= 16 MiB)
    first = w.span().buffer;
    EXPECT_GT(a.stats().reserved, reserved);
  }
  EXPECT_EQ(a.stats().reserved, reserved) << "a kept allocation is not reserved";
  EXPECT_GE(a.stats().retained, 20ull << 20);
  const size_t blocks = a.stats().blocks;
  Buffer again = a.allocate(20ull << 20, "the next module's weight");
  EXPECT_EQ(again.span().buffer, first) << "not the kept allocation";
  EXPECT_EQ(a.stats().retained, 0u);
  EXPECT_EQ(a.stats().blocks, blocks) << "a new allocation was made";
  again.reset();
  // Past the limit the oldest kept ones go back to the driver.
  { Buffer x = a.allocate(30ull << 20, "x"), y = a.allocate(30ull << 20, "y"); }
  EXPECT_LE(a.stats().retained, 50ull << 20);
}

TEST(Memory, KeptAllocationsGiveWayToTheBudget) {
  const ScopedEnv budget("VGGT_EDGE_MEMORY_BUDGET_MB", "200");
  Context ctx;
  Allocator& a = ctx.allocator();
  { Buffer w = a.allocate(20ull << 20, "w"); }
  ASSERT_GT(a.stats().retained, 0u);
  // Fits the budget only once the kept 20 MiB are given back.
  Buffer big = a.allocate(190ull << 20, "big");
  EXPECT_EQ(a.stats().retained, 0u);
  EXPECT_LE(a.stats().reserved, a.stats().budget);
}

TEST(Memory, BudgetExceededIsAClearError) {
  Context& ctx = context();
  Allocator& a = ctx.allocator();
  const uint64_t too_much = a.stats().budget + (1ull << 20);
  try {
    Buffer b = a.allocate(too_much, "aggregator.frame_blocks.0.attn.qkv output");
    FAIL() << "allocation beyond the budget succeeded";
  } catch (const OutOfDeviceMemory& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("device out of memory"), std::string::npos) << msg;
    EXPECT_NE(msg.find("qkv output"), std::string::npos) << msg;
  }
}

TEST(Memory, UploadDownloadRoundTrip) {
  Context& ctx = context();
  auto data = random_floats(12345, test_seed());
  Tensor t = Tensor::from_host(ctx, {12345}, data.data(), "t");
  EXPECT_EQ(t.to_host(ctx), data);
  EXPECT_THROW(t.upload(ctx, data.data(), 4), Error);
}

// A context of its own whose allocator never maps memory: every host copy is staged.
std::unique_ptr<Context> staging_context() {
  ::setenv("VGGT_EDGE_FORCE_STAGING", "1", 1);
  std::unique_ptr<Context> ctx;
  try {
    ctx = std::make_unique<Context>();
  } catch (...) {
    ::unsetenv("VGGT_EDGE_FORCE_STAGING");
    throw;
  }
  ::unsetenv("VGGT_EDGE_FORCE_STAGING");
  return ctx;
}

TEST(MemoryStaging, UploadDispatchDownload) {
  const uint32_t seed = test_seed();
  auto ctx = staging_context();
  ASSERT_FALSE(ctx->allocator().host_visible());
  const int64_t n = 100003;  // many workgroups, not a multiple of anything
  auto ah = random_floats(n, seed), bh = random_floats(n, seed + 1);
  {
    Tensor a = Tensor::from_host(*ctx, {n}, ah.data(), "a"), b = Tensor::from_host(*ctx, {n}, bh.data(), "b");
    Tensor y(*ctx, {n}, DType::F32, "y");
    ASSERT_EQ(a.view().span.host, nullptr) << "the staging path was not taken";
    Recorder rec(*ctx);
    ops::add(rec, a, b, y);  // reads the uploads (transfer write -> shader read)
    rec.run();
    std::vector<float> want(n);
    for (int64_t i = 0; i < n; ++i) want[i] = ah[i] + bh[i];
    EXPECT_EQ(y.to_host(*ctx), want) << "seed " << seed;  // reads the dispatch's writes (shader write -> transfer read)
    // Overwrite an input the dispatch read, dispatch again, download: the second round sees the new data.
    a.upload(*ctx, bh.data(), size_t(n) * 4);
    ops::mul(rec, a, b, y);
    rec.run();
    for (int64_t i = 0; i < n; ++i) want[i] = bh[i] * bh[i];
    EXPECT_EQ(y.to_host(*ctx), want) << "seed " << seed;
  }
  EXPECT_EQ(ctx->validation_messages(), 0);
}

TEST(MemoryStaging, RoundTripSpansSeveralStagingChunks) {
  const uint32_t seed = test_seed();
  auto ctx = staging_context();
  const int64_t n = (64 << 20) / 4 + 12345;  // staging copies go in 64 MiB chunks: two of them
  auto data = random_floats(n, seed);
  {
    Tensor t = Tensor::from_host(*ctx, {n}, data.data(), "t");
    EXPECT_EQ(t.to_host(*ctx), data) << "seed " << seed;
  }
}

TEST(Memory, PeakTracksLiveBytes) {
  Context& ctx = context();
  Allocator& a = ctx.allocator();
  a.reset_peak();
  const uint64_t base = a.stats().in_use;
  { Buffer b = a.allocate(3 << 20, "peak"); }
  EXPECT_GE(a.stats().peak_in_use, base + (3u << 20));
  EXPECT_EQ(a.stats().in_use, base);
}

TEST(TensorViews, RowsAreSubRangesNotCopies) {
  Context& ctx = context();
  std::vector<float> data(6 * 4);
  for (size_t i = 0; i < data.size(); ++i) data[i] = float(i);
  Tensor t = Tensor::from_host(ctx, {6, 4}, data.data(), "t");
  TensorView v = t.view().rows(2, 3);
  EXPECT_EQ(v.shape, (Shape{3, 4}));
  EXPECT_EQ(v.span.buffer, t.view().span.buffer);
  EXPECT_EQ(v.span.offset, t.view().span.offset + 2 * 4 * 4);
  EXPECT_THROW(t.view().rows(5, 2), Error);
  EXPECT_THROW(t.view().reshaped({5, 5}), Error);
}

}  // namespace
}  // namespace vge::test

// The sub-allocator: tensors share blocks, freed ranges coalesce, the budget is
// enforced with a clear out-of-memory error, and copies round-trip.
#include <gtest/gtest.h>

#include "runtime/vk_check.h"
#include "support/gpu_fixture.h"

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

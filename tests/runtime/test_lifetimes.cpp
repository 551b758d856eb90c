// Buffer lifetimes: the recorder holds what its dispatches bind until run() (a tensor freed right
// after recording keeps its memory, nobody else gets it), refuses views of freed tensors, and an
// allocator destroyed under live buffers says so, counts them and stays memory-safe.
#include <gtest/gtest.h>

#include "ops/elementwise.h"
#include "runtime/instance.h"
#include "support/gpu_fixture.h"
#include "support/scoped_env.h"

namespace vge::test {
namespace {

TEST(Lifetimes, TensorFreedAfterRecordingLivesUntilRun) {
  Context& ctx = context();
  const int64_t n = 5000;
  std::vector<float> zeros(n, 0.f), sevens(n, 7.f), nines(n, 9.f);
  GuardedTensor x(ctx, {n}, &zeros);
  Recorder rec(ctx);
  const uint64_t in_use = ctx.allocator().stats().in_use;
  {
    Tensor addend = Tensor::from_host(ctx, {n}, sevens.data(), "addend");
    ops::add(rec, x, addend, x);
  }  // freed here, before run()
  EXPECT_GT(ctx.allocator().stats().in_use, in_use) << "the recorder must still hold the addend";
  // Without the hold this would take the addend's range and overwrite it before the add runs.
  Tensor other = Tensor::from_host(ctx, {n}, nines.data(), "other");
  rec.run();
  EXPECT_EQ(x.to_host()[0], 7.f);
  EXPECT_EQ(x.to_host()[n - 1], 7.f);
  other = Tensor{};
  EXPECT_EQ(ctx.allocator().stats().in_use, in_use) << "run() must let go of what it held";
  EXPECT_EQ(x.corrupted_guards(), 0u);
}

TEST(Lifetimes, MemoryOnlyRecordingHoldsLikeARealRun) {
  Context& ctx = context();
  const int64_t n = 5000;
  GuardedTensor x(ctx, {n});
  Recorder rec(ctx);
  rec.set_memory_only(true);
  const uint64_t in_use = ctx.allocator().stats().in_use;
  {
    Tensor addend(ctx, {n}, DType::F32, "addend");
    ops::add(rec, x, addend, x);
  }
  EXPECT_GT(ctx.allocator().stats().in_use, in_use);
  rec.run();
  EXPECT_EQ(ctx.allocator().stats().in_use, in_use);
}

TEST(Lifetimes, ViewsOfFreedOrEmptyTensorsAreRefused) {
  Context& ctx = context();
  const int64_t n = 64;
  GuardedTensor x(ctx, {n});
  Recorder rec(ctx);
  TensorView stale;
  {
    Tensor t(ctx, {n}, DType::F32, "t");
    stale = t.view();
  }
  try {
    ops::add(rec, x, stale, x);
    FAIL() << "a view of a freed tensor was bound";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("already freed"), std::string::npos) << e.what();
  }
  const TensorView empty{BufferSpan{}, {n}, DType::F32};  // what a released weight's view is
  EXPECT_THROW(ops::add(rec, x, empty, x), Error);
  EXPECT_EQ(rec.pending(), 0u);
}

TEST(Lifetimes, AllocatorDestroyedUnderLiveBuffersReportsThemAndStaysSafe) {
  const size_t before = Allocator::live_at_destruction();
  auto ctx = std::make_unique<Context>();
  Buffer survivor = ctx->allocate(1024, "survivor");
  testing::internal::CaptureStderr();
  {
    ScopedEnv no_abort("VGGT_EDGE_VALIDATE", nullptr);  // with it set (debug runs, tests) this aborts
    ctx.reset();
  }
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(Allocator::live_at_destruction(), before + 1);
  EXPECT_NE(err.find("1 live buffer(s) (survivor"), std::string::npos) << err;
  survivor.reset();  // its allocator is gone: a no-op, not a use after free (ASan checks)
  EXPECT_FALSE(survivor);
}

}  // namespace
}  // namespace vge::test

// Synchronization across submissions and the profiler's timestamps: what one run() (or a staging
// copy) writes, the next run's first dispatch reads, checked by the validation layer's
// synchronization validation; a dispatch's start timestamp comes after the previous one's end.
#include <gtest/gtest.h>

#include "ops/elementwise.h"
#include "runtime/instance.h"
#include "support/gpu_fixture.h"
#include "support/scoped_env.h"

namespace vge::test {
namespace {

// A context of its own with synchronization validation on (and staged copies: transfer writes).
std::unique_ptr<Context> sync_validated_context() {
  ScopedEnv staging("VGGT_EDGE_FORCE_STAGING", "1");
  ContextOptions o;
  o.validation = true;
  o.sync_validation = true;
  return std::make_unique<Context>(o);
}

TEST(RecorderSync, EachRunSeesThePreviousRunsAndCopiesWrites) {
  if (!validation_requested()) GTEST_SKIP() << "needs the validation layer (VGGT_EDGE_VALIDATE=1)";
  auto ctx = sync_validated_context();
  const int64_t n = 4099;
  std::vector<float> ones(n, 1.f);
  Tensor x = Tensor::from_host(*ctx, {n}, ones.data(), "x");  // a transfer write
  Tensor one = Tensor::from_host(*ctx, {n}, ones.data(), "one");
  Recorder rec(*ctx);
  for (int run = 0; run < 3; ++run) {  // RAW and WAW on x across submissions
    ops::add(rec, x, one, x);
    rec.run();
  }
  x.upload(*ctx, ones.data(), n * 4);  // WAW / WAR of a copy after the dispatches
  ops::add(rec, x, one, x);
  rec.run();
  const auto host = x.to_host(*ctx);  // a transfer read after the dispatch
  EXPECT_EQ(host[0], 2.f);
  EXPECT_EQ(host[n - 1], 2.f);
  EXPECT_EQ(ctx->validation_messages(), 0) << "synchronization validation reported hazards (printed above)";
}

TEST(RecorderTimestamps, StartIsWrittenAfterThePreviousDispatchEnds) {
  Context& ctx = context();
  if (!ctx.caps().timestamps) GTEST_SKIP() << "no timestamps on this device";
  const int64_t n = 1 << 16;
  std::vector<float> zeros(n, 0.f), ones(n, 1.f);
  Tensor x = Tensor::from_host(ctx, {n}, zeros.data(), "x"), one = Tensor::from_host(ctx, {n}, ones.data(), "one");
  Recorder rec(ctx);
  for (int i = 0; i < 20; ++i) ops::add(rec, x, one, x);
  rec.run();
  const auto& r = rec.records();
  ASSERT_EQ(r.size(), 20u);
  for (size_t i = 1; i < r.size(); ++i)
    EXPECT_GE(r[i].gpu_begin_us, r[i - 1].gpu_end_us) << "dispatch " << i << " started before " << i - 1 << " ended";
}

}  // namespace
}  // namespace vge::test

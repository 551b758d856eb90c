// Error paths of submissions: a failed submit leaves the recorder and the context reusable (a test
// hook makes vkQueueSubmit fail), a device that does not finish becomes a DeviceTimeout naming the
// work instead of a wait forever, and the timeout's environment variable is checked.
#include <gtest/gtest.h>

#include "ops/elementwise.h"
#include "runtime/instance.h"
#include "support/gpu_fixture.h"
#include "support/scoped_env.h"

namespace vge::test {
namespace {

TEST(RecorderErrors, FailedSubmitLeavesRecorderAndContextReusable) {
  Context& ctx = context();
  const int64_t n = 300;
  std::vector<float> zeros(n, 0.f), ones(n, 1.f);
  GuardedTensor x(ctx, {n}, &zeros), one(ctx, {n}, &ones);
  Recorder rec(ctx);
  {
    Tensor scratch(ctx, {n}, DType::F32, "scratch");
    ops::add(rec, x, one, scratch);
    rec.hold(std::move(scratch));
  }
  ops::add(rec, x, one, x);
  const size_t live = ctx.allocator().live_allocations();
  ctx.inject_for_testing({.fail_submits = 1});
  EXPECT_THROW(rec.run(), Error);
  EXPECT_EQ(rec.pending(), 0u) << "the failed work must be dropped";
  EXPECT_LT(ctx.allocator().live_allocations(), live) << "held scratch tensors must be freed";
  EXPECT_FALSE(ctx.device_lost());
  ops::add(rec, x, one, x);  // the same recorder records and runs again
  rec.run();
  EXPECT_EQ(x.to_host()[0], 1.f) << "the failed submission must not have run";
  EXPECT_EQ(rec.records().size(), 1u);
}

TEST(RecorderErrors, FailedStagingCopyLeavesContextReusable) {
  ScopedEnv staging("VGGT_EDGE_FORCE_STAGING", "1");
  Context ctx;  // every host copy is a one-shot submission
  const int64_t n = 64;
  std::vector<float> v(n, 3.f), back(n, 0.f);
  Tensor t(ctx, {n}, DType::F32, "t");
  ctx.inject_for_testing({.fail_submits = 1});
  EXPECT_THROW(t.upload(ctx, v.data(), n * 4), Error);
  t.upload(ctx, v.data(), n * 4);
  EXPECT_EQ(t.to_host(ctx)[n - 1], 3.f);  // the failed copy's command buffer was freed, the pool reusable
}

TEST(RecorderErrors, DeviceThatDoesNotFinishIsAClearError) {
  Context ctx;  // its own: after a timeout a context refuses more work
  const int64_t n = 64;
  std::vector<float> ones(n, 1.f);
  Tensor x = Tensor::from_host(ctx, {n}, ones.data(), "x");
  Recorder rec(ctx);
  ops::add(rec, x, x, x);
  ctx.inject_for_testing({.time_out_next_wait = true});
  try {
    rec.run();
    FAIL() << "no error";
  } catch (const DeviceTimeout& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("did not finish a submission of 1 dispatches (add"), std::string::npos) << what;
    EXPECT_NE(what.find("VGGT_EDGE_FENCE_TIMEOUT_S"), std::string::npos) << what;
  }
  EXPECT_TRUE(ctx.device_lost());
  EXPECT_EQ(rec.pending(), 0u);
  ops::add(rec, x, x, x);
  EXPECT_THROW(rec.run(), DeviceTimeout);  // refused: the device is considered hung
}

TEST(FenceTimeout, FromEnvironmentWithAGenerousDefault) {
  {
    ScopedEnv unset("VGGT_EDGE_FENCE_TIMEOUT_S", nullptr);
    EXPECT_FALSE(fence_timeout_from_environment().has_value());
  }
  {
    ScopedEnv env("VGGT_EDGE_FENCE_TIMEOUT_S", "2.5");
    EXPECT_EQ(fence_timeout_from_environment().value(), 2.5);
  }
  for (const char* bad : {"abc", "-1", "10s", "inf"}) {
    ScopedEnv env("VGGT_EDGE_FENCE_TIMEOUT_S", bad);
    EXPECT_THROW(fence_timeout_from_environment(), Error) << bad;
  }
  EXPECT_EQ(fence_timeout_ns(0), UINT64_MAX);  // 0: wait forever
  EXPECT_EQ(fence_timeout_ns(1.5), 1500000000ull);
  DeviceCaps gpu, cpu;
  gpu.vk_type = VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU;
  cpu.vk_type = VK_PHYSICAL_DEVICE_TYPE_CPU;
  EXPECT_EQ(default_fence_timeout_s(gpu), 600.0);
  EXPECT_GT(default_fence_timeout_s(cpu), default_fence_timeout_s(gpu));
  EXPECT_GT(context().fence_timeout_s(), 0.0);
}

}  // namespace
}  // namespace vge::test

// The recorder: many dependent dispatches in one submission are ordered by its
// barriers, timestamps are recorded, and contract violations are errors.
#include <gtest/gtest.h>

#include "ops/elementwise.h"
#include "runtime/vk_check.h"
#include "support/gpu_fixture.h"

namespace vge::test {
namespace {

TEST(Recorder, DependentDispatchesInOneSubmitAreOrdered) {
  // 1500 chained adds (more than one descriptor pool and one query pool hold):
  // a missing barrier between them would lose increments.
  Context& ctx = context();
  const int64_t n = 1001;
  std::vector<float> zeros(n, 0.f), ones(n, 1.f);
  GuardedTensor x(ctx, {n}, &zeros), one(ctx, {n}, &ones);
  Recorder rec(ctx);
  const int steps = 1500;
  for (int i = 0; i < steps; ++i) ops::add(rec, x, one, x);
  EXPECT_EQ(rec.pending(), size_t(steps));
  rec.run();
  for (float v : x.to_host()) ASSERT_EQ(v, float(steps));
  ASSERT_EQ(rec.records().size(), size_t(steps));
  if (ctx.caps().timestamps) {
    for (auto& r : rec.records()) EXPECT_GE(r.gpu_us, 0.0);
    EXPECT_GT(rec.gpu_span_us(), 0.0);
  }
  EXPECT_EQ(rec.records()[0].info.op, "add");
  // The recorder is reusable after run().
  ops::add(rec, x, one, x);
  rec.run();
  EXPECT_EQ(x.to_host()[0], float(steps + 1));
}

TEST(Recorder, MemoryOnlyRecordsButExecutesNothingAndStillChecks) {
  Context& ctx = context();
  const int64_t n = 257;
  std::vector<float> zeros(n, 0.f), ones(n, 1.f);
  GuardedTensor x(ctx, {n}, &zeros), one(ctx, {n}, &ones);
  Recorder rec(ctx);
  rec.set_memory_only(true);
  rec.keep_history(true);
  for (int i = 0; i < 3; ++i) ops::add(rec, x, one, x);
  EXPECT_EQ(rec.pending(), 3u);
  rec.run();
  for (float v : x.to_host()) ASSERT_EQ(v, 0.f) << "memory-only must not execute dispatches";
  EXPECT_EQ(rec.records().size(), 3u);
  EXPECT_EQ(rec.history().size(), 3u);
  EXPECT_EQ(rec.pending(), 0u);
  // Binding limits are still enforced: a memory plan must fail where the real run would.
  const uint64_t range = ctx.caps().max_storage_buffer_range;
  if (range < (1ull << 31)) {
    Tensor big(ctx, {int64_t(range / 4) + 64}, DType::F32, "big");
    const Kernel& k = ctx.kernel({"elementwise", {BindingKind::Storage, BindingKind::Storage, BindingKind::Storage},
                                  sizeof(ops::ElementwisePush), {64, 0}});
    ops::ElementwisePush push{1, 1, 1.f};
    EXPECT_THROW(rec.dispatch(k, {big.view().span, big.view().span, big.view().span}, push, {1}), Error);
  }
  // Back to normal: the same recorder executes again.
  rec.set_memory_only(false);
  ops::add(rec, x, one, x);
  rec.run();
  EXPECT_EQ(x.to_host()[0], 1.f);
}

TEST(Recorder, RejectsWrongBindingCountAndPushSize) {
  Context& ctx = context();
  const Kernel& k = ctx.kernel({"elementwise", {BindingKind::Storage, BindingKind::Storage, BindingKind::Storage},
                                sizeof(ops::ElementwisePush), {64, 0}});
  Tensor t(ctx, {16}, DType::F32, "t");
  Recorder rec(ctx);
  ops::ElementwisePush push{16, 16, 1.f};
  EXPECT_THROW(rec.dispatch(k, {t.view().span, t.view().span}, push, {1}), Error);
  EXPECT_THROW(rec.dispatch(k, {t.view().span, t.view().span, t.view().span}, uint32_t(1), {1}), Error);
  EXPECT_THROW(rec.dispatch(k, {t.view().span, t.view().span, t.view().span}, push,
                            {ctx.caps().max_workgroup_count[0] + 1u}), Error);
  EXPECT_EQ(rec.pending(), 0u);
}

TEST(Recorder, RejectsBindingsLargerThanMaxStorageBufferRange) {
  Context& ctx = context();
  const uint64_t range = ctx.caps().max_storage_buffer_range;
  if (range >= (1ull << 31)) GTEST_SKIP() << "device allows bindings of " << range << " bytes";
  const int64_t n = int64_t(range / 4) + 64;
  Tensor big(ctx, {n}, DType::F32, "big");
  const Kernel& k = ctx.kernel({"elementwise", {BindingKind::Storage, BindingKind::Storage, BindingKind::Storage},
                                sizeof(ops::ElementwisePush), {64, 0}});
  Recorder rec(ctx);
  ops::ElementwisePush push{1, 1, 1.f};
  try {
    rec.dispatch(k, {big.view().span, big.view().span, big.view().span}, push, {1});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("maxStorageBufferRange"), std::string::npos) << e.what();
  }
  // The op itself splits such tensors into legal chunks.
  ops::scale(rec, big, 2.f, big);
  EXPECT_GE(rec.pending(), 2u);
  rec.run();
}

TEST(Pipelines, AreBuiltOncePerSpecialisation) {
  Context& ctx = context();
  KernelSpec spec{"elementwise", {BindingKind::Storage, BindingKind::Storage, BindingKind::Storage},
                  sizeof(ops::ElementwisePush), {64, 3}};
  const Kernel& a = ctx.kernel(spec);
  const Kernel& b = ctx.kernel(spec);
  EXPECT_EQ(&a, &b);
  spec.spec[1] = 4;
  EXPECT_NE(&ctx.kernel(spec), &a);
  EXPECT_THROW(ctx.kernel({"no_such_shader", {}, 0, {}}), Error);
  EXPECT_THROW(ctx.kernel({"elementwise", {}, 4096, {}}), Error);  // push constants beyond the limit
}

}  // namespace
}  // namespace vge::test

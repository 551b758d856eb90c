// VGGT-1B at the frame counts users run, recorded memory-only from its config alone (no 5 GB
// checkpoint: model/shapes_only_checkpoint.h), inside a 2 GiB device budget (lavapipe's heap,
// and the budget of a small edge GPU): every dispatch's bindings are checked against the device
// limits as in a real run, and every tensor is allocated and freed as in a real run. S = 8 at 518²
// is what `reconstruct --frames 8 --mode pad` runs; S = 32 at 518×392 must peak at ≤ 2.0 GB (with fp16
// storage for the kept layers). tools/device_profiles.sh runs these under each device profile.
#include <gtest/gtest.h>

#include "model/residency.h"
#include "model/shapes_only_checkpoint.h"
#include "model/vggt.h"
#include "support/gpu_fixture.h"
#include "support/scoped_env.h"

namespace vge::test {
namespace {

struct MemoryRun {
  uint64_t peak = 0;
  size_t dispatches = 0;
  DType layers = DType::F32;
  bool storage_16bit = false;  // the device's: fp16 layer outputs need it
};

MemoryRun record_1b(int64_t S, int64_t W, int64_t H) {
  ScopedEnv budget("VGGT_EDGE_MEMORY_BUDGET_MB", "2048");
  Context ctx;  // its own allocator, with the 2 GiB budget
  const model::VggtConfig cfg = model::vggt_1b_config();
  const model::HeadSet heads = model::parse_heads("camera,depth,point");
  model::Weights weights(ctx, model::shapes_only_checkpoint(cfg, "int8"));
  model::apply_residency("auto", weights, cfg, heads, S, H, W);
  Tensor images(ctx, {S, 3, H, W}, DType::F32, "images");
  Recorder rec(ctx);
  rec.set_memory_only(true);
  rec.keep_history(true);
  ctx.allocator().reset_peak();
  const model::VggtOutputs out = model::Vggt(weights, cfg, heads).forward(rec, images);
  return {ctx.allocator().stats().peak_in_use, rec.history().size(), out.layer_storage, ctx.caps().storage_16bit};
}

TEST(MemoryOnly1B, EightSquareFramesRecordWithinTheBudget) {
  const MemoryRun r = record_1b(8, 518, 518);
  EXPECT_GT(r.dispatches, 1000u);
  EXPECT_LE(r.peak, 2048ull << 20);
  std::printf("[ memory   ] VGGT-1B int8, S=8 518x518: peak %s, %zu dispatches\n", format_bytes(r.peak).c_str(),
              r.dispatches);
}

TEST(MemoryOnly1B, ThirtyTwoFramesAt518x392PeakAtMostTwoGigabytes) {
  const MemoryRun r = record_1b(32, 518, 392);
  // 4 kept layers of 32 frames (1.09 GB in fp32) exceed a quarter of 2 GiB: fp16 where the device can
  // store it. Without 16-bit storage (the MoltenVK and Mali profiles) they stay fp32, 545 MB more:
  // the forward must still fit the 2 GiB budget it recorded in (it did: no out-of-memory error).
  if (r.storage_16bit) {
    EXPECT_EQ(r.layers, DType::F16);
    EXPECT_LE(r.peak, 2'000'000'000ull);
  } else {
    EXPECT_LE(r.peak, 2048ull << 20);
  }
  std::printf("[ memory   ] VGGT-1B int8, S=32 518x392: peak %s, %zu dispatches\n", format_bytes(r.peak).c_str(),
              r.dispatches);
}

}  // namespace
}  // namespace vge::test

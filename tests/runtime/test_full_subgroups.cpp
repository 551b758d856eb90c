// Attention's kernel is one full subgroup per workgroup: its pipeline pins the subgroup size and
// requires full subgroups, and a device that cannot promise them is refused with a clear error.
#include <gtest/gtest.h>

#include "ops/attention.h"
#include "support/gpu_fixture.h"
#include "support/scoped_kernel_options.h"

namespace vge::test {
namespace {

TEST(FullSubgroups, AttentionPipelineRequiresThem) {
  Context& ctx = context();
  if (!ctx.caps().compute_full_subgroups) GTEST_SKIP() << "attention is refused here (next test)";
  // An unusual row count: a pipeline this binary has not built yet, so the observer sees it.
  ScopedKernelOptions rows(ctx, [](KernelOptions& o) { o.attention_rows = 7; });
  std::vector<KernelSpec> built;
  ctx.set_kernel_observer([&](const KernelSpec& s) { built.push_back(s); });
  const int64_t B = 1, N = 9, heads = 2, d = 8;
  const auto qkv_host = random_floats(size_t(B * N * 3 * heads * d), test_seed());
  Tensor qkv = Tensor::from_host(ctx, {B, N, 3 * heads * d}, qkv_host.data(), "qkv");
  Tensor o(ctx, {B, N, heads * d}, DType::F32, "o");
  Recorder rec(ctx);
  ops::attention_qkv(rec, qkv, heads, o);
  rec.run();
  ctx.set_kernel_observer({});
  bool seen = false;
  for (const KernelSpec& s : built)
    if (s.shader == "attention") {
      seen = true;
      EXPECT_TRUE(s.require_full_subgroups);
      EXPECT_EQ(s.required_subgroup_size, ctx.caps().subgroup_size);
    }
  EXPECT_TRUE(seen) << "no attention pipeline was built";
}

TEST(FullSubgroups, DeviceWithoutThemIsRefusedByName) {
  DeviceCaps caps;
  caps.name = "Old GPU 1.1";
  caps.compute_full_subgroups = false;
  try {
    require_full_subgroups_supported(caps, "attention");
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("kernel attention"), std::string::npos) << what;
    EXPECT_NE(what.find("Old GPU 1.1"), std::string::npos) << what;
    EXPECT_NE(what.find("computeFullSubgroups"), std::string::npos) << what;
  }
  caps.compute_full_subgroups = true;
  EXPECT_NO_THROW(require_full_subgroups_supported(caps, "attention"));
}

}  // namespace
}  // namespace vge::test

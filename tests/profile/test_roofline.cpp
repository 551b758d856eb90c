// The roof microbenchmarks: their shaders compute what they claim (so the FLOPs and bytes
// counted are really done), and measure_roof returns positive finite figures.
#include <gtest/gtest.h>

#include <cmath>

#include "profile/roofline.h"
#include "support/gpu_fixture.h"

namespace vge::test {
namespace {

using profile::RoofBandwidthPush;
using profile::RoofFmaPush;

TEST(RoofShaders, FmaChainsComputeTheRecurrence) {
  Context& ctx = context();
  const uint32_t local = std::max<uint32_t>(ctx.caps().subgroup_size, 1), groups = 3, chains = 4;
  const uint32_t n = groups * local;
  Buffer out = ctx.allocate(uint64_t(n) * 16, "out");
  const Kernel& k = ctx.kernel({"roof_fma", {BindingKind::Storage}, sizeof(RoofFmaPush), {local, chains}});
  const RoofFmaPush push{5, 0.9f, 0.01f};
  Recorder rec(ctx);
  rec.dispatch(k, {out.span()}, push, {groups});
  rec.run();
  std::vector<float> got(size_t(n) * 4);
  ctx.download(out.span(), got.data(), got.size() * 4);
  const float offs[4] = {0.f, 0.25f, 0.5f, 0.75f};
  for (uint32_t g = 0; g < n; ++g) {
    const uint32_t lid = g % local;
    for (int comp = 0; comp < 4; ++comp) {
      double sum = 0;
      for (uint32_t c = 0; c < chains; ++c) {
        double acc = double(float(lid + c)) * 1e-3 + offs[comp];
        for (uint32_t s = 0; s < 4 * push.iters; ++s) acc = acc * double(push.a) + double(push.b);
        sum += acc;
      }
      ASSERT_NEAR(got[g * 4 + comp], sum, 1e-5 * std::max(1.0, std::fabs(sum))) << "invocation " << g << " component " << comp;
    }
  }
}

TEST(RoofShaders, BandwidthKernelCopiesAndSumsEveryElement) {
  Context& ctx = context();
  const uint32_t local = std::max<uint32_t>(ctx.caps().subgroup_size, 1);
  const uint32_t n4 = 1000, per_group = 96;  // uneven: the last block is partial
  const uint32_t groups = (n4 + per_group - 1) / per_group;
  const auto src_h = random_floats(size_t(n4) * 4, test_seed());
  Buffer src = ctx.allocate(uint64_t(n4) * 16, "src"), dst = ctx.allocate(uint64_t(n4) * 16, "dst");
  ctx.upload(src.span(), src_h.data(), src_h.size() * 4);
  for (bool texel : {false, true}) {
    for (uint32_t mode : {0u, 1u}) {
      const Kernel& k = ctx.kernel({texel ? "roof_bandwidth_texel" : "roof_bandwidth",
                                    {texel ? BindingKind::UniformTexel : BindingKind::Storage, BindingKind::Storage},
                                    sizeof(RoofBandwidthPush), {local, mode}});
      const std::vector<float> zeros(size_t(n4) * 4, 0.f);
      ctx.upload(dst.span(), zeros.data(), zeros.size() * 4);
      Recorder rec(ctx);
      const Binding sb = texel ? Binding(src.span(), VK_FORMAT_R32G32B32A32_SFLOAT) : Binding(src.span());
      rec.dispatch(k, {sb, dst.span()}, RoofBandwidthPush{n4, per_group}, {groups});
      rec.run();
      std::vector<float> got(size_t(n4) * 4);
      ctx.download(dst.span(), got.data(), got.size() * 4);
      const std::string what = std::string(texel ? "texel " : "storage ") + (mode ? "read" : "copy");
      if (mode == 0) {
        ASSERT_EQ(got, src_h) << what;
        continue;
      }
      // Each invocation's four components sum its strided elements of its group's block.
      double want_total = 0, got_total = 0;
      for (float v : src_h) want_total += v;
      for (uint32_t i = 0; i < groups * local * 4; ++i) got_total += got[i];
      EXPECT_NEAR(got_total, want_total, 1e-3) << what;
      const uint32_t inv = local + 1;  // group 1, lane 1: elements 96+1, 96+1+L, ...
      for (int c = 0; c < 4; ++c) {
        double want = 0;
        for (uint32_t i = per_group + 1; i < 2 * per_group; i += local) want += src_h[i * 4 + c];
        EXPECT_NEAR(got[inv * 4 + c], want, 1e-4) << what;
      }
    }
  }
}

TEST(Roofline, MicrobenchmarksReturnPositiveFiniteFigures) {
  Context& ctx = context();
  const profile::Roof roof = profile::measure_roof(ctx, {5.0, 1, 16ull << 20});
  EXPECT_TRUE(std::isfinite(roof.fma_gflops) && roof.fma_gflops > 0) << roof.fma_gflops;
  EXPECT_TRUE(std::isfinite(roof.bandwidth_gbps) && roof.bandwidth_gbps > 0) << roof.bandwidth_gbps;
  EXPECT_GT(roof.ridge(), 0);
  EXPECT_FALSE(roof.fma_variant.empty());
  EXPECT_FALSE(roof.bandwidth_variant.empty());
  int fma = 0, bw = 0;
  for (const auto& m : roof.measurements) {
    EXPECT_TRUE(std::isfinite(m.value) && m.value > 0) << m.variant;
    EXPECT_GT(m.us, 0) << m.variant;
    (m.kind == "fma" ? fma : bw)++;
    // The best is the maximum of the variants.
    EXPECT_LE(m.value, m.kind == "fma" ? roof.fma_gflops : roof.bandwidth_gbps) << m.variant;
  }
  EXPECT_GE(fma, 2);
  EXPECT_GE(bw, 2);
  std::printf("[roof] %.2f GFLOP/s (%s), %.2f GB/s (%s)\n", roof.fma_gflops, roof.fma_variant.c_str(),
              roof.bandwidth_gbps, roof.bandwidth_variant.c_str());
}

}  // namespace
}  // namespace vge::test

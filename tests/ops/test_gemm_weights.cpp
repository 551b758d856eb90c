// The GEMM with weights in every device format (fp32 prepared, fp16, int8 ± mean, int8 groups
// 16/32/128, int4 groups 32/64/128 ± offset), on each kernel that runs here (rotate: the CPU-device kernel, packed and
// plain weight orders; tiled: the GPU kernel), with every fused epilogue (bias, GELU, ReLU,
// residual + LayerScale in place and out of place). The reference is the double-accumulating
// CPU product with the weights the kernel represents (quant::dequantize), so the bound is the
// fp32 accumulation bound of test_gemm.cpp: quantisation error is tested in tests/quant.
// Odd shapes: K with partial texels / partial rotation blocks, N and M not multiples of tiles.
#include <gtest/gtest.h>

#include <cstdlib>

#include "gemm_epilogue_cases.h"
#include "gemm_test_support.h"
#include "ops/gemm.h"
#include "ops/ref/reference.h"
#include "support/gpu_fixture.h"

namespace vge::test {
namespace {

struct WCase {
  ops::WeightFormat fmt;
  const char* kernel;  // VGGT_EDGE_GEMM_KERNEL for the case ("rotate" uploads packed weights)
  int64_t M, N, K;
  Epi epi;
  int64_t group = 64;  // int4, int8 groups
  bool variant = true;  // int8: allow per-row means; int4: offsets; f32: prepared (vs plain view)
};

std::string case_name(const ::testing::TestParamInfo<WCase>& p) {
  const auto& c = p.param;
  std::string v = c.fmt == ops::WeightFormat::I4 ? (c.variant ? "_offset" : "_sym")
                  : c.fmt == ops::WeightFormat::I8 ? (c.variant ? "_mean" : "_nomean")
                  : c.fmt == ops::WeightFormat::F32 ? (c.variant ? "_prepared" : "_plain") : "";
  const bool grouped = c.fmt == ops::WeightFormat::I4 || c.fmt == ops::WeightFormat::I8G;
  return std::string(ops::weight_format_name(c.fmt)) + v + (grouped ? "_g" + std::to_string(c.group) : "") +
         "_" + c.kernel + "_M" + std::to_string(c.M) + "_N" + std::to_string(c.N) + "_K" + std::to_string(c.K) + "_" +
         epi_name(c.epi);
}

void PrintTo(const WCase& c, std::ostream* os) { *os << case_name({c, 0}); }

class GemmWeights : public ::testing::TestWithParam<WCase> {};

TEST_P(GemmWeights, MatchesReferenceWithItsOwnWeights) {
  const WCase c = GetParam();
  Context& ctx = context();
  const ScopedKernelOptions kernel(ctx, [&](KernelOptions& o) { o.gemm_kernel = parse_gemm_kernel(c.kernel); });  // before the upload: it packs for the kernel
  const uint32_t seed = test_seed();
  auto xh = random_floats(c.M * c.K, seed), wh = random_floats(c.N * c.K, seed + 1),
       bh = random_floats(c.N, seed + 2), gh = random_floats(c.N, seed + 3), rh = random_floats(c.M * c.N, seed + 4);
  // Rows with a clear offset, so int8's per-row mean and int4's offsets are exercised.
  for (int64_t n = 0; n < c.N; n += 3)
    for (int64_t k = 0; k < c.K; ++k) wh[n * c.K + k] = 0.25f * wh[n * c.K + k] + 0.6f;

  std::vector<float> w_eff;
  TestWeight quantised;
  Tensor plain;
  ops::GemmWeight w;
  if (c.fmt == ops::WeightFormat::F32 && !c.variant) {  // the [N, K] tensor as is
    plain = Tensor::from_host(ctx, {c.N, c.K}, wh.data(), "w");
    w = plain.view();
    w_eff = wh;
  } else {
    quantised = upload_test_weight(ctx, c.fmt, wh, c.N, c.K, c.variant, c.group);
    w = quantised.device.weight;
    w_eff = quantised.values;
    if (c.fmt == ops::WeightFormat::I8) {
      EXPECT_EQ(quantised.device.weight.has_mean, c.variant) << "offset rows should use a mean exactly when allowed";
    }
  }
  EXPECT_EQ(w.packed_lanes != 0, std::string(c.kernel) == "rotate" && (c.fmt != ops::WeightFormat::F32 || c.variant))
      << "uploads pick the rotate kernel's packed order exactly when it runs";

  const bool in_place = c.epi == Epi::ResidualInPlace;
  GuardedTensor x(ctx, {c.M, c.K}, &xh), b(ctx, {c.N}, &bh), g(ctx, {c.N}, &gh), r(ctx, {c.M, c.N}, &rh),
      y(ctx, {c.M, c.N}, in_place ? &rh : nullptr);
  const TensorView bv = b.view(), gv = g.view(), rv = r.view(), yv = y.view();
  ops::LinearEpilogue epi;
  const bool with_bias = c.epi != Epi::Relu && c.epi != Epi::ResidualInPlace;
  if (c.epi == Epi::BiasGelu) epi.act = ops::Activation::Gelu;
  if (c.epi == Epi::Relu) epi.act = ops::Activation::Relu;
  if (in_place) {
    epi.residual = &yv;  // y = y + γ ⊙ (x·Ŵᵀ): Block's `x = x + ls(proj(..))`
    epi.gamma = &gv;
  }
  if (c.epi == Epi::BiasResidualGamma) {
    epi.residual = &rv;
    epi.gamma = &gv;
  }
  Recorder rec(ctx);
  ops::linear(rec, x, w, with_bias ? &bv : nullptr, y, epi);
  rec.run();

  std::vector<float> want(c.M * c.N);
  ref::linear(xh, w_eff, with_bias ? std::span<const float>(bh) : std::span<const float>(), c.M, c.N, c.K, want,
              c.epi == Epi::BiasGelu);
  for (int64_t m = 0; m < c.M; ++m)
    for (int64_t n = 0; n < c.N; ++n) {
      float& v = want[m * c.N + n];
      if (c.epi == Epi::Relu) v = std::max(v, 0.0f);
      if (epi.residual) v = rh[m * c.N + n] + gh[n] * v;
    }
  // fp32 accumulation of K products of magnitude <= ~1 (as test_gemm.cpp), plus the residual add.
  expect_linear_result(case_name({c, 0}), y, want, 2e-6 * double(c.K) + 2e-6, 0.0, 1e-11, {&x, &b, &g, &r});
}

std::vector<WCase> cases() {
  using F = ops::WeightFormat;
  std::vector<WCase> v;
  // Every format through both kernels on shapes with tails everywhere.
  for (F f : {F::F32, F::F16, F::I8, F::I4, F::I8G})
    for (const char* k : {"rotate", "tiled"}) {
      v.push_back({f, k, 33, 257, 68, Epi::Bias});
      v.push_back({f, k, 19, 70, 1028, Epi::BiasResidualGamma});  // unrolled blocks + a partial block
      v.push_back({f, k, 5, 9, 4, Epi::ResidualInPlace});
    }
  // Wide layers on the rotate kernel: a tile wider than N (192 of 256 columns at 16 lanes) and one
  // that fits it (128, after narrow_rotate_tile), every epilogue operand.
  for (F f : {F::F32, F::F16, F::I8, F::I4, F::I8G}) {
    v.push_back({f, "rotate", 37, 192, 260, Epi::BiasResidualGamma});
    v.push_back({f, "rotate", 9, 128, 1028, Epi::BiasGelu});
  }
  v.push_back({F::F32, "rotate", 5, 64, 36, Epi::ResidualInPlace});
  // Epilogues and variants on the CPU-device kernel.
  v.push_back({F::F32, "rotate", 130, 96, 256, Epi::BiasGelu});
  v.push_back({F::F32, "rotate", 17, 300, 588, Epi::Relu, 64, false});  // plain view; K of the 14x14 patch embed
  v.push_back({F::F32, "rotate", 1, 1, 4, Epi::Bias});
  v.push_back({F::F32, "tiled", 3, 5, 7, Epi::BiasGelu});  // K % 4 != 0: only the tiled kernel takes it
  v.push_back({F::F16, "rotate", 64, 129, 36, Epi::BiasGelu});
  v.push_back({F::I8, "rotate", 40, 64, 300, Epi::BiasGelu, 64, false});
  v.push_back({F::I8, "rotate", 7, 33, 2304, Epi::ResidualInPlace});  // a 3x3 conv of 256 channels
  v.push_back({F::I8, "tiled", 9, 17, 52, Epi::Relu, 64, false});
  v.push_back({F::I4, "rotate", 21, 40, 200, Epi::BiasGelu, 32});
  v.push_back({F::I4, "rotate", 21, 40, 200, Epi::Bias, 128, false});
  v.push_back({F::I4, "tiled", 11, 23, 96, Epi::ResidualInPlace, 32, false});
  // int8 groups: K not a multiple of the group (a partial last group), groups smaller than a
  // rotation block (16: one per texel), and the 128 the quantiser uses, across partial blocks.
  v.push_back({F::I8G, "rotate", 21, 40, 300, Epi::BiasGelu, 128});
  v.push_back({F::I8G, "rotate", 13, 35, 1028, Epi::ResidualInPlace, 128});
  v.push_back({F::I8G, "rotate", 9, 17, 52, Epi::Relu, 16});
  v.push_back({F::I8G, "rotate", 33, 66, 200, Epi::BiasResidualGamma, 32});
  v.push_back({F::I8G, "tiled", 11, 23, 97, Epi::Bias, 32});  // K % 4 != 0
  v.push_back({F::I8G, "tiled", 7, 30, 300, Epi::BiasGelu, 128});
  // Weights over 8 MiB are written into device memory on two threads (ops/gemm_weight.cpp), split
  // at a row block: N not a multiple of the lanes, K with a partial texel / rotation block.
  v.push_back({F::F32, "rotate", 3, 1101, 2052, Epi::Bias});
  v.push_back({F::I8, "rotate", 3, 2101, 4100, Epi::Bias});
  v.push_back({F::F32, "tiled", 3, 1101, 2053, Epi::Bias});
  return v;
}

INSTANTIATE_TEST_SUITE_P(Formats, GemmWeights, ::testing::ValuesIn(cases()), case_name);

TEST(GemmWeightsErrors, RotateRefusesKNotAMultipleOfFour) {
  const ScopedKernelOptions kernel(context(), [](KernelOptions& o) { o.gemm_kernel = GemmKernel::Rotate; });
  EXPECT_THROW(ops::gemm_plan(context(), ops::WeightFormat::F32, 7, false), Error);
}

TEST(GemmWeightsErrors, PackedWeightOnAnotherKernelIsAnError) {
  Context& ctx = context();
  const ScopedKernelOptions device_choice(ctx, [](KernelOptions& o) { o.gemm_kernel.reset(); });
  if (ops::gemm_plan(ctx, ops::WeightFormat::F32, 8, false).kernel != ops::GemmKernel::Rotate)
    GTEST_SKIP() << "weights are packed only where the rotate kernel is the device's choice";
  auto wh = random_floats(4 * 8, test_seed());
  auto t = ops::upload_weight_f32(ctx, wh.data(), 4, 8, "w");
  ASSERT_NE(t.weight.packed_lanes, 0u);
  Tensor x(ctx, {2, 8}, DType::F32, "x"), y(ctx, {2, 4}, DType::F32, "y");
  const ScopedKernelOptions tiled(ctx, [](KernelOptions& o) { o.gemm_kernel = GemmKernel::Tiled; });
  Recorder rec(ctx);
  EXPECT_THROW(ops::linear(rec, x, t.weight, nullptr, y), Error);
  EXPECT_EQ(rec.pending(), 0u);
}

TEST(GemmWeightsPacking, RotatedOrderPutsEachStepsLaneTexelsSideBySide) {
  // 3 rows of 3 texels, S = 2: rows padded to 4 texels and N to 4 rows.
  std::vector<uint32_t> rows(3 * 12);
  for (size_t i = 0; i < rows.size(); ++i) rows[i] = uint32_t(i);
  int64_t packed_words = 0;
  const auto p = ops::pack_rotated(rows.data(), 3, 12, 2, &packed_words);
  ASSERT_EQ(packed_words, 16);
  ASSERT_EQ(p.size(), size_t(4 * 16));
  // texel((n/S)*T + b*S + s)*S + n%S) = row n, chunk b*S + (s + n) % S.
  auto texel = [&](int64_t idx) { return p[size_t(idx * 4)]; };
  EXPECT_EQ(texel((0 * 4 + 0 * 2 + 0) * 2 + 0), rows[0 * 12 + 0 * 4]);  // n0 b0 s0 -> chunk 0
  EXPECT_EQ(texel((0 * 4 + 0 * 2 + 0) * 2 + 1), rows[1 * 12 + 1 * 4]);  // n1 b0 s0 -> chunk 1
  EXPECT_EQ(texel((0 * 4 + 0 * 2 + 1) * 2 + 1), rows[1 * 12 + 0 * 4]);  // n1 b0 s1 -> chunk 0
  EXPECT_EQ(texel((0 * 4 + 1 * 2 + 0) * 2 + 0), rows[0 * 12 + 2 * 4]);  // n0 b1 s0 -> chunk 2
  EXPECT_EQ(texel((0 * 4 + 1 * 2 + 1) * 2 + 0), 0u);                    // chunk 3: row padding
  EXPECT_EQ(texel((1 * 4 + 0 * 2 + 0) * 2 + 0), rows[2 * 12 + 0 * 4]);  // n2 in the second row block
  EXPECT_EQ(texel((1 * 4 + 0 * 2 + 0) * 2 + 1), 0u);                    // n3: padding row
}

}  // namespace
}  // namespace vge::test

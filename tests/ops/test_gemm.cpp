// GEMM (nn.Linear) on the device vs the double-accumulating CPU reference:
// odd shapes on every axis, bias and GELU epilogues, guard regions, and an M
// large enough that X spans more than one maxStorageBufferRange binding.
#include <gtest/gtest.h>

#include <algorithm>

#include <random>

#include "ops/gemm.h"
#include "ops/ref/reference.h"
#include "support/gpu_fixture.h"

namespace vge::test {
namespace {

struct GemmCase {
  int64_t M, N, K;
  bool bias;
  bool gelu;
};

// Readable parameters in ctest's listing (instead of a byte dump).
void PrintTo(const GemmCase& c, std::ostream* os) {
  *os << c.M << "x" << c.N << "x" << c.K << (c.bias ? " bias" : "") << (c.gelu ? " gelu" : "");
}

std::string case_name(const ::testing::TestParamInfo<GemmCase>& p) {
  const auto& c = p.param;
  return "M" + std::to_string(c.M) + "_N" + std::to_string(c.N) + "_K" + std::to_string(c.K) +
         (c.bias ? "_bias" : "") + (c.gelu ? "_gelu" : "");
}

class Gemm : public ::testing::TestWithParam<GemmCase> {};

void run_case(const GemmCase& c, uint32_t seed) {
  Context& ctx = context();
  auto xh = random_floats(c.M * c.K, seed), wh = random_floats(c.N * c.K, seed + 1),
       bh = random_floats(c.N, seed + 2);
  GuardedTensor x(ctx, {c.M, c.K}, &xh), w(ctx, {c.N, c.K}, &wh), b(ctx, {c.N}, &bh), y(ctx, {c.M, c.N});
  Recorder rec(ctx);
  const TensorView bv = b.view();
  ops::linear(rec, x, w, c.bias ? &bv : nullptr, y, c.gelu ? ops::Activation::Gelu : ops::Activation::None);
  rec.run();
  std::vector<float> want(c.M * c.N);
  ref::linear(xh, wh, c.bias ? std::span<const float>(bh) : std::span<const float>(), c.M, c.N, c.K, want, c.gelu);
  // fp32 accumulation of K products of magnitude <= 1: error grows ~ sqrt(K) ulps of the sum.
  expect_close(y.to_host(), want, 2e-6 * double(c.K) + 1e-6, 1e-11, case_name({c, 0}));
  EXPECT_EQ(y.corrupted_guards(), 0u) << "write outside Y";
  EXPECT_EQ(x.corrupted_guards() + w.corrupted_guards() + b.corrupted_guards(), 0u) << "inputs modified";
}

TEST_P(Gemm, MatchesReference) { run_case(GetParam(), test_seed()); }

INSTANTIATE_TEST_SUITE_P(
    Shapes, Gemm,
    ::testing::Values(GemmCase{1, 1, 1, false, false}, GemmCase{1, 3, 5, true, false},
                      GemmCase{3, 5, 7, true, false}, GemmCase{33, 257, 65, true, false},
                      GemmCase{257, 33, 1025, true, false}, GemmCase{1025, 3, 33, false, false},
                      GemmCase{64, 64, 64, true, false}, GemmCase{130, 96, 256, true, true},
                      GemmCase{17, 1024, 64, false, true}, GemmCase{5, 7, 4, true, true}),
    case_name);

// Seeded random shapes next to the fixed list: odd M, N, K (the seed is logged by test_seed(),
// each shape by SCOPED_TRACE and in expect_close's message).
TEST(GemmRandom, SeededOddShapes) {
  const uint32_t seed = test_seed();
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int64_t> m(0, 99), n(0, 99), k(0, 199);
  std::bernoulli_distribution coin(0.5);
  for (int i = 0; i < 4; ++i) {
    const GemmCase c{2 * m(rng) + 1, 2 * n(rng) + 1, 2 * k(rng) + 1, coin(rng), coin(rng)};
    SCOPED_TRACE(case_name({c, 0}) + " seed " + std::to_string(seed));
    run_case(c, seed + uint32_t(i) * 3);
  }
}

TEST(GemmLarge, SplitsRowsAcrossBindings) {
  // X is 32868 x 1024 fp32 = 128.4 MiB > lavapipe's 128 MiB maxStorageBufferRange.
  Context& ctx = context();
  const int64_t K = 1024, N = 4;
  // One binding of X: the smaller of maxStorageBufferRange and maxTexelBufferElements (floats).
  const uint64_t binding_floats = std::min<uint64_t>(ctx.caps().max_storage_buffer_range / 4, ctx.caps().max_texel_buffer_elements);
  if (binding_floats >= (1ull << 28)) GTEST_SKIP() << "device allows bindings of " << binding_floats << " floats";
  const int64_t M = int64_t(binding_floats / K) + 100;
  run_case({M, N, K, true, false}, test_seed());
}

TEST(GemmErrors, RejectsMismatchedShapes) {
  Context& ctx = context();
  Tensor x(ctx, {4, 8}, DType::F32, "x"), w(ctx, {3, 7}, DType::F32, "w"), y(ctx, {4, 3}, DType::F32, "y");
  Recorder rec(ctx);
  try {
    ops::linear(rec, x, w, nullptr, y);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("does not end in K=7"), std::string::npos) << e.what();
  }
  EXPECT_EQ(rec.pending(), 0u);
}

}  // namespace
}  // namespace vge::test

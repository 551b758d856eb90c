// Elementwise ops vs the CPU definitions, including broadcasting, GELU (erf) and SiLU.
#include <gtest/gtest.h>

#include <cmath>

#include "ops/elementwise.h"
#include "ops/ref/reference.h"
#include "support/gpu_fixture.h"

namespace vge::test {
namespace {

class ElementwiseT : public ::testing::TestWithParam<int64_t> {};

TEST_P(ElementwiseT, BinaryWithBroadcast) {
  const int64_t n = GetParam();
  Context& ctx = context();
  const uint32_t seed = test_seed();
  // add/mul/scale at exactly n elements (1, 257, 1025 … included); the broadcast case adds one row of
  // length 3 (8 where n is a multiple of 4: the vec4 kernel) over n/len rows (at least one row).
  const int64_t len = n % 4 == 0 ? 8 : 3, rows = std::max<int64_t>(n / len, 1), total = rows * len;
  auto ah = random_floats(n, seed), bh = random_floats(n, seed + 1), rh = random_floats(len, seed + 2),
       ch = random_floats(total, seed + 3);
  GuardedTensor a(ctx, {n}, &ah), b(ctx, {n}, &bh), sum(ctx, {n}), prod(ctx, {n}), scaled(ctx, {n}),
      c(ctx, {rows, len}, &ch), r(ctx, {len}, &rh), bsum(ctx, {rows, len});
  Recorder rec(ctx);
  ops::add(rec, a, b, sum);
  ops::mul(rec, a, b, prod);
  ops::scale(rec, a, -2.5f, scaled);
  ops::add(rec, c, r, bsum);
  rec.run();
  std::vector<float> w_sum(n), w_prod(n), w_scaled(n), w_bsum(total);
  for (int64_t i = 0; i < n; ++i) {
    w_sum[i] = ah[i] + bh[i];
    w_prod[i] = ah[i] * bh[i];
    w_scaled[i] = ah[i] * -2.5f;
  }
  for (int64_t i = 0; i < total; ++i) w_bsum[i] = ch[i] + rh[i % len];
  expect_close(sum.to_host(), w_sum, 0, 0, "add");
  expect_close(prod.to_host(), w_prod, 0, 0, "mul");
  expect_close(scaled.to_host(), w_scaled, 0, 0, "scale");
  expect_close(bsum.to_host(), w_bsum, 0, 0, "add broadcast");
  EXPECT_EQ(sum.corrupted_guards() + prod.corrupted_guards() + bsum.corrupted_guards() + scaled.corrupted_guards(), 0u);
  EXPECT_EQ(a.corrupted_guards() + b.corrupted_guards() + c.corrupted_guards() + r.corrupted_guards(), 0u)
      << "inputs' guards modified";
}

TEST_P(ElementwiseT, Activations) {
  const int64_t n = GetParam();
  Context& ctx = context();
  auto xh = random_floats(n, test_seed(), -8.f, 8.f);
  GuardedTensor x(ctx, {n}, &xh), gelu(ctx, {n}), relu(ctx, {n}), ex(ctx, {n}), sig(ctx, {n});
  Recorder rec(ctx);
  ops::unary(rec, ops::Elementwise::Gelu, x, gelu);
  ops::unary(rec, ops::Elementwise::Relu, x, relu);
  ops::unary(rec, ops::Elementwise::Exp, x, ex);
  ops::unary(rec, ops::Elementwise::Sigmoid, x, sig);
  rec.run();
  std::vector<float> wg(n), wr(n), we(n), ws(n);
  for (int64_t i = 0; i < n; ++i) {
    wg[i] = ref::gelu(xh[i]);
    wr[i] = std::max(xh[i], 0.f);
    we[i] = std::exp(xh[i]);
    ws[i] = ref::sigmoid(xh[i]);
  }
  expect_close(gelu.to_host(), wg, 2e-6, 1e-12, "gelu (erf)");
  expect_close(relu.to_host(), wr, 0, 0, "relu");
  // GLSL allows exp() an error of 3 + 2|x| ulp; at |x| <= 8 that is 19 ulp, we ask for ~8 (1e-6 relative).
  expect_close(ex.to_host(), we, 1e-6 * 2981.0, 1e-12, "exp");
  expect_close(sig.to_host(), ws, 1e-6, 1e-12, "sigmoid");
  EXPECT_EQ(gelu.corrupted_guards() + relu.corrupted_guards() + ex.corrupted_guards() + sig.corrupted_guards(), 0u);
}

// Multiples of 4 run the vec4 kernel, the others the float one.
INSTANTIATE_TEST_SUITE_P(Sizes, ElementwiseT, ::testing::Values(1, 3, 4, 33, 257, 1025, 1028, 100003, 100004));

TEST(ElementwiseVec4, ViewsThatStartInsideAVec4TakeTheFloatKernel) {
  // a, b and y one element into their tensors: sizes allow vec4s, the offsets do not.
  Context& ctx = context();
  const int64_t n = 4004;
  auto ah = random_floats(n + 1, test_seed()), bh = random_floats(n + 1, test_seed() + 1);
  Tensor a = Tensor::from_host(ctx, {n + 1, 1}, ah.data(), "a"), b = Tensor::from_host(ctx, {n + 1, 1}, bh.data(), "b");
  Tensor y(ctx, {n + 1, 1}, DType::F32, "y"), g(ctx, {n + 1, 1}, DType::F32, "g");
  Recorder rec(ctx);
  ops::add(rec, a.view().rows(1, n).reshaped({n}), b.view().rows(1, n).reshaped({n}), y.view().rows(1, n).reshaped({n}));
  ops::unary(rec, ops::Elementwise::Relu, a.view().rows(1, n).reshaped({n}), g.view().rows(1, n).reshaped({n}));
  rec.run();
  const auto yh = y.to_host(ctx), gh = g.to_host(ctx);
  for (int64_t i = 1; i <= n; ++i) {
    ASSERT_EQ(yh[i], ah[i] + bh[i]) << "add at " << i;
    ASSERT_EQ(gh[i], std::max(ah[i], 0.f)) << "relu at " << i;
  }
}

TEST(ElementwiseGelu, IsTheErfFormNotTanh) {
  // At x = -3 the erf GELU is -0.0040497; the tanh approximation gives -0.0036374.
  Context& ctx = context();
  std::vector<float> xh{-3.f, 1.f, 0.5f};
  GuardedTensor x(ctx, {3}, &xh), y(ctx, {3});
  Recorder rec(ctx);
  ops::unary(rec, ops::Elementwise::Gelu, x, y);
  rec.run();
  auto got = y.to_host();
  EXPECT_NEAR(got[0], -0.0040496886f, 2e-7);
  EXPECT_NEAR(got[1], 0.8413447f, 2e-7);
  EXPECT_NEAR(got[2], 0.3457312f, 2e-7);
}

TEST(ElementwiseLarge, SameSizeAndBroadcastOperandsBeyondOneBinding) {
  // More floats than one storage binding holds (128 MiB on lavapipe): a same-size b is split
  // with a; a broadcast row restarts in every chunk. Found by a memory-only S=10 run of VGGT-1B.
  Context& ctx = context();
  const uint64_t range = ctx.caps().max_storage_buffer_range;
  if (range >= (1ull << 30)) GTEST_SKIP() << "device allows bindings of " << range << " bytes";
  const int64_t len = 1000, rows = int64_t(range / 4) / len + 7, n = rows * len;
  std::vector<float> ah(n), bh(n), rh(len);
  for (int64_t i = 0; i < n; ++i) {
    ah[size_t(i)] = float(i % 1009);
    bh[size_t(i)] = float(i % 997) * 0.5f;
  }
  for (int64_t i = 0; i < len; ++i) rh[size_t(i)] = float(i) * 0.25f;
  Tensor a = Tensor::from_host(ctx, {rows, len}, ah.data(), "a"), b = Tensor::from_host(ctx, {rows, len}, bh.data(), "b"),
         r = Tensor::from_host(ctx, {len}, rh.data(), "r"), y(ctx, {rows, len}, DType::F32, "y");
  Recorder rec(ctx);
  ops::add(rec, a, b, y);
  rec.run();
  auto got = y.to_host(ctx);
  for (int64_t i = 0; i < n; i += 4099) ASSERT_EQ(got[size_t(i)], ah[size_t(i)] + bh[size_t(i)]) << i;
  ASSERT_EQ(got[size_t(n - 1)], ah[size_t(n - 1)] + bh[size_t(n - 1)]);
  ops::add(rec, a, r, y);
  rec.run();
  got = y.to_host(ctx);
  for (int64_t i = 0; i < n; i += 4099) ASSERT_EQ(got[size_t(i)], ah[size_t(i)] + rh[size_t(i % len)]) << i;
  ASSERT_EQ(got[size_t(n - 1)], ah[size_t(n - 1)] + rh[size_t((n - 1) % len)]);
}

TEST(ElementwiseErrors, RejectsNonBroadcastingShapes) {
  Context& ctx = context();
  Tensor a(ctx, {4, 5}, DType::F32, "a"), b(ctx, {3}, DType::F32, "b"), y(ctx, {4, 5}, DType::F32, "y");
  Recorder rec(ctx);
  EXPECT_THROW(ops::add(rec, a, b, y), Error);
}

TEST(Silu, MatchesDefinition) {
  Context& ctx = context();
  auto x = random_floats(1001, test_seed(), -9, 9);
  GuardedTensor tx(ctx, {1001}, &x), ty(ctx, {1001});
  Recorder rec(ctx);
  ops::unary(rec, ops::Elementwise::Silu, tx, ty);
  rec.run();
  std::vector<float> want(1001);
  for (size_t i = 0; i < want.size(); ++i) want[i] = x[i] * ref::sigmoid(x[i]);
  expect_close(ty.to_host(), want, 5e-6, 1e-12, "silu");
}

}  // namespace
}  // namespace vge::test

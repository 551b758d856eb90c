// shaders/kcenter.comp: the GPU squared distances and running minimum equal
// the CPU ones on odd sizes (both texel variants), outputs stay inside their ranges.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "ops/kcenter.h"
#include "ops/ref/reference.h"
#include "support/gpu_fixture.h"

namespace vge::test {
namespace {

struct Size {
  int64_t n, d, k;
};
void PrintTo(const Size& s, std::ostream* os) { *os << "n=" << s.n << " d=" << s.d << " k=" << s.k; }

class KCenterDistances : public ::testing::TestWithParam<Size> {};

// Runs the traversal over guarded outputs and checks min_dist against the CPU:
// min_j ||x_i - c_j||² over the GPU's own centres, -1 at the centres.
TEST_P(KCenterDistances, EqualCpu) {
  const auto [n, d, k] = GetParam();
  Context& ctx = context();
  auto xh = random_floats(size_t(n * d), test_seed(), -2.f, 2.f);
  GuardedTensor x(ctx, {n, d}, &xh), min_dist(ctx, {n}), partial(ctx, {ops::kcenter_partial_words(ctx, n)}),
      result(ctx, {k + 1});
  Recorder rec(ctx);
  const int64_t first = n / 3;
  ops::record_farthest_first(rec, x, first, k, {min_dist.view(), partial.view(), result.view()});
  rec.run();
  const auto got = ops::read_farthest_first(ctx, {min_dist.view(), partial.view(), result.view()}, k);
  ASSERT_EQ(got.order.size(), size_t(k));
  EXPECT_EQ(got.order[0], first);

  const std::vector<int64_t> centres(got.order.begin(), got.order.end());
  const std::vector<float> want = ref::kcenter_min_distances(xh, n, d, centres);
  double max_d2 = 0;
  for (float v : want) max_d2 = std::max(max_d2, double(v));
  // float sums of d terms of size <= 16: relative error ~ d * 2^-24.
  expect_close(got.min_dist, want, 1e-6 * double(d) * 16.0, 1e-10, "min_dist");
  EXPECT_NEAR(got.radius, std::sqrt(max_d2), 1e-5 * std::max(1.0, std::sqrt(max_d2))) << "covering radius";
  EXPECT_EQ(min_dist.corrupted_guards() + partial.corrupted_guards() + result.corrupted_guards(), 0u);
}

// D % 4 == 0 takes the vec4 texel variant, other D the scalar one; N odd and around the
// register block (4) and workgroup (8 rows) boundaries.
INSTANTIATE_TEST_SUITE_P(OddSizes, KCenterDistances,
                         ::testing::Values(Size{1, 1, 1}, Size{2, 3, 2}, Size{5, 4, 1}, Size{7, 5, 3}, Size{9, 8, 9},
                                           Size{33, 7, 5}, Size{257, 64, 6}, Size{1025, 130, 4}, Size{3001, 33, 3}),
                         [](const auto& info) {
                           return "n" + std::to_string(info.param.n) + "_d" + std::to_string(info.param.d) + "_k" +
                                  std::to_string(info.param.k);
                         });

TEST(KCenterOp, RejectsBadArguments) {
  Context& ctx = context();
  Tensor x(ctx, {4, 3}, DType::F32, "x");
  ops::KCenterBuffers b(ctx, 4, 2);
  Recorder rec(ctx);
  EXPECT_THROW(ops::record_farthest_first(rec, x, 4, 2, b.views()), Error);  // first out of range
  EXPECT_THROW(ops::record_farthest_first(rec, x, 0, 5, b.views()), Error);  // k > N
  ops::KCenterBuffers small(ctx, 4, 1);
  EXPECT_THROW(ops::record_farthest_first(rec, x, 0, 2, small.views()), Error);  // result sized for k = 1
  EXPECT_EQ(rec.pending(), 0u);
}

}  // namespace
}  // namespace vge::test

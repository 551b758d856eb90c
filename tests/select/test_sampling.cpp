// uniform: the paper's formula; random: distinct, in range, reproducible by seed, unbiased.
#include <gtest/gtest.h>

#include <set>

#include "select/sampling.h"
#include "select_test_util.h"
#include "vggt_edge/error.h"

namespace vge::test {
namespace {

TEST(SelectUniform, IsThePapersFormula) {
  for (int64_t n : {1, 2, 7, 17, 100, 1501}) {
    for (int64_t k = 1; k <= std::min<int64_t>(n, 40); ++k) {
      const auto u = select::select_uniform(n, k);
      ASSERT_EQ(int64_t(u.size()), k);
      for (int64_t j = 0; j < k; ++j) {
        const int64_t want = k == 1 ? 0 : int64_t(std::floor(double(j) * double(n - 1) / double(k - 1)));
        EXPECT_EQ(u[size_t(j)], want) << "n=" << n << " k=" << k << " j=" << j;
      }
      EXPECT_TRUE(distinct_ascending(u, n)) << "n=" << n << " k=" << k;
      if (k > 1) {
        EXPECT_EQ(u.back(), n - 1) << "the last frame is always chosen";
      }
    }
  }
}

TEST(SelectUniform, KnownValues) {
  EXPECT_EQ(select::select_uniform(10, 4), (std::vector<int64_t>{0, 3, 6, 9}));
  EXPECT_EQ(select::select_uniform(17, 5), (std::vector<int64_t>{0, 4, 8, 12, 16}));
  EXPECT_EQ(select::select_uniform(5, 5), (std::vector<int64_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(select::select_uniform(8, 3), (std::vector<int64_t>{0, 3, 7}));  // floor(7/2) = 3
}

TEST(SelectRandom, DistinctInRangeAndReproducible) {
  for (int64_t n : {1, 5, 30, 1000}) {
    for (int64_t k : {int64_t(1), std::min<int64_t>(n, 3), n / 2 + 1, n}) {
      const auto a = select::select_random(n, k, 42), b = select::select_random(n, k, 42);
      ASSERT_EQ(int64_t(a.size()), k);
      EXPECT_TRUE(distinct_ascending(a, n));
      EXPECT_EQ(a, b) << "same seed, same frames";
    }
  }
  // Different seeds give different subsets (overwhelmingly likely for 10 of 1000; fixed seeds).
  EXPECT_NE(select::select_random(1000, 10, 1), select::select_random(1000, 10, 2));
}

TEST(SelectRandom, EveryFrameEquallyLikely) {
  // 20 000 draws of 3 of 12: each frame expected 5000 times; 5 sigma is about +-320.
  const int64_t n = 12, k = 3, draws = 20000;
  std::vector<int> count(n, 0);
  for (int64_t s = 0; s < draws; ++s)
    for (int64_t i : select::select_random(n, k, uint64_t(s))) ++count[size_t(i)];
  for (int64_t i = 0; i < n; ++i) EXPECT_NEAR(count[size_t(i)], draws * k / n, 320) << "frame " << i;
}

TEST(SelectSampling, RejectsBadK) {
  EXPECT_THROW(select::select_uniform(5, 0), Error);
  EXPECT_THROW(select::select_uniform(5, 6), Error);
  EXPECT_THROW(select::select_random(5, -1, 0), Error);
  EXPECT_THROW(select::select_random(0, 1, 0), Error);
}

}  // namespace
}  // namespace vge::test

// Metric k-center (farthest-first): equals the naive definition on random data and on
// integer data full of ties (CPU and GPU), is within 2x of the brute-forced optimum,
// and returns k distinct frames even when all frames are duplicates.
#include <gtest/gtest.h>

#include "select/kcenter.h"
#include "select_test_util.h"
#include "support/gpu_fixture.h"
#include "vggt_edge/error.h"

namespace vge::test {
namespace {

TEST(SelectKCenterCpu, EqualsNaiveFarthestFirstOnRandomData) {
  const uint32_t seed = test_seed();
  for (int trial = 0; trial < 8; ++trial) {
    const auto e = random_embeddings(60 + 7 * trial, 3 + trial, seed + trial);
    const int64_t k = 1 + trial * 3, first = trial * 5 % e.n;
    const auto r = select::farthest_first_cpu(e, first, k);
    EXPECT_EQ(r.order, naive_farthest_first(e, first, k)) << "trial " << trial;
    EXPECT_NEAR(r.radius, radius_of(e, r.order), 1e-12);
    EXPECT_TRUE(distinct_ascending(r.indices, e.n));
  }
}

TEST(SelectKCenterCpu, EqualsNaiveWithTies) {
  // Binary coordinates in 3-D: only 8 distinct points among 40 frames, every distance a tie.
  for (uint32_t s = 0; s < 5; ++s) {
    const auto e = integer_embeddings(40, 3, 2, test_seed() + s);
    for (int64_t k : {2, 5, 8, 12, 40}) EXPECT_EQ(select::farthest_first_cpu(e, 0, k).order, naive_farthest_first(e, 0, k)) << k;
  }
}

TEST(SelectKCenterCpu, WithinTwiceTheOptimum) {
  const uint32_t seed = test_seed();
  for (int trial = 0; trial < 30; ++trial) {
    const auto e = trial % 3 ? random_embeddings(9, 2, seed + trial) : integer_embeddings(10, 2, 3, seed + trial);
    for (int64_t k = 1; k <= 4; ++k) {
      const double opt = brute_force_optimum(e, k);
      for (int64_t first : {int64_t(0), e.n - 1}) {
        const auto r = select::farthest_first_cpu(e, first, k);
        EXPECT_LE(r.radius, 2 * opt + 1e-12) << "trial " << trial << " k " << k;
        EXPECT_GE(r.radius, opt - 1e-12) << "no selection beats the optimum";
      }
    }
  }
}

TEST(SelectKCenterCpu, DuplicatesGiveKDistinctFrames) {
  select::Embeddings e;
  e.n = 12;
  e.dim = 4;
  e.data.assign(48, 1.25f);
  const auto r = select::farthest_first_cpu(e, 3, 7);
  EXPECT_EQ(r.indices.size(), 7u);
  EXPECT_TRUE(distinct_ascending(r.indices, 12));
  EXPECT_EQ(r.order, (std::vector<int64_t>{3, 0, 1, 2, 4, 5, 6})) << "ties go to the lowest index";
  EXPECT_EQ(r.radius, 0.0);
  EXPECT_EQ(select::farthest_first_cpu(e, 0, 12).indices.size(), 12u);
}

TEST(SelectKCenterCpu, FirstCentreOptions) {
  const auto e = random_embeddings(40, 3, test_seed());
  EXPECT_EQ(select::first_centre_index(e, select::FirstCentre::Frame0, 9), 0);
  // Medoid = least sum of distances to all frames, by brute force.
  int64_t medoid = 0;
  double best = 1e300;
  for (int64_t i = 0; i < e.n; ++i) {
    double s = 0;
    for (int64_t j = 0; j < e.n; ++j) s += dist(e, i, j);
    if (s < best) best = s, medoid = i;
  }
  EXPECT_EQ(select::first_centre_index(e, select::FirstCentre::Medoid, 0), medoid);
  const int64_t r1 = select::first_centre_index(e, select::FirstCentre::Random, 5);
  EXPECT_EQ(r1, select::first_centre_index(e, select::FirstCentre::Random, 5));
  EXPECT_TRUE(r1 >= 0 && r1 < e.n);
  const auto r = select::select_kcenter(e, {5, select::FirstCentre::Medoid, 0}, nullptr);
  EXPECT_EQ(r.order.front(), medoid);
  EXPECT_THROW(select::parse_first_centre("middle"), Error);
}

TEST(SelectKCenterCpu, RejectsBadArguments) {
  const auto e = random_embeddings(5, 2, 1);
  EXPECT_THROW(select::farthest_first_cpu(e, 0, 0), Error);
  EXPECT_THROW(select::farthest_first_cpu(e, 0, 6), Error);
  EXPECT_THROW(select::farthest_first_cpu(e, 5, 2), Error);
}

// GPU path of select_kcenter: the same frames as the CPU on random data (a GPU choice
// that differs must be a near-tie: its CPU distance within float rounding of the max).
TEST(SelectKCenterGpu, SelectionMatchesCpu) {
  Context& ctx = context();
  const uint32_t seed = test_seed();
  for (auto [n, d, k] : {std::tuple<int64_t, int64_t, int64_t>{1, 1, 1}, {7, 3, 7}, {33, 5, 4}, {257, 64, 20}, {1000, 130, 31}, {1500, 1024, 30}}) {
    const auto e = random_embeddings(n, d, seed + uint32_t(n));
    const auto gpu = select::select_kcenter(e, {k, select::FirstCentre::Frame0, 0}, &ctx);
    const auto cpu = select::farthest_first_cpu(e, 0, k);
    EXPECT_NE(gpu.backend.find("vulkan"), std::string::npos);
    ASSERT_EQ(gpu.order.size(), size_t(k));
    for (int64_t t = 1; t < k; ++t) {
      if (gpu.order[size_t(t)] == cpu.order[size_t(t)]) continue;
      const std::vector<int64_t> prefix(gpu.order.begin(), gpu.order.begin() + t);
      const double chosen = to_set(e, gpu.order[size_t(t)], prefix), best = to_set(e, cpu.order[size_t(t)], prefix);
      EXPECT_NEAR(chosen, best, 1e-5 * best) << "n=" << n << " step " << t << ": not a farthest frame";
      break;  // after a near-tie swap the traversals legitimately diverge
    }
    EXPECT_NEAR(gpu.radius, radius_of(e, gpu.order), 1e-5 * std::max(1.0, gpu.radius)) << "n=" << n;
    EXPECT_TRUE(distinct_ascending(gpu.indices, n));
  }
}

TEST(SelectKCenterGpu, EqualsNaiveWithTiesExactly) {
  // Integer coordinates: float sums are exact in any order, so the GPU must break every
  // tie like the definition (lowest index).
  Context& ctx = context();
  for (auto [n, d, levels] : {std::tuple<int64_t, int64_t, int>{50, 3, 2}, {101, 8, 3}, {300, 17, 2}, {64, 4, 1}}) {
    const auto e = integer_embeddings(n, d, levels, test_seed() + uint32_t(n));
    for (int64_t k : {int64_t(1), int64_t(9), n / 2, n}) {
      const auto gpu = select::select_kcenter(e, {k, select::FirstCentre::Frame0, 0}, &ctx);
      EXPECT_EQ(gpu.order, naive_farthest_first(e, 0, k)) << "n=" << n << " d=" << d << " k=" << k;
      EXPECT_TRUE(distinct_ascending(gpu.indices, n)) << "k distinct frames even when all are duplicates";
    }
  }
}

}  // namespace
}  // namespace vge::test

// k-center along the sequence (select/sequence_path.h): the path coordinate is the running
// sum of embedding steps plus the floor, the 1-D solver reaches the brute-force optimum on
// random paths (ties and repeated coordinates included), and bad input is refused.
#include <gtest/gtest.h>

#include <random>

#include "select/sequence_path.h"
#include "select_test_util.h"
#include "support/gpu_fixture.h"
#include "vggt_edge/error.h"

namespace vge::test {
namespace {

// The path coordinate as one value per frame: embeddings of dimension 1.
select::Embeddings line_embeddings(const std::vector<float>& x) {
  select::Embeddings e;
  e.n = int64_t(x.size());
  e.dim = 1;
  e.data = x;
  return e;
}

TEST(SelectSequencePath, CoordinatesAreStepsPlusTheFloor) {
  // Steps 3, 1, 0 (a still frame), 2: mean 1.5, floor 0.75.
  const auto s = select::path_coordinates(line_embeddings({0, 3, 2, 2, 4}));
  const double f = select::kPathFloor * 1.5;
  const std::vector<double> want{0, 3 + f, 4 + 2 * f, 4 + 3 * f, 6 + 4 * f};
  ASSERT_EQ(s.size(), want.size());
  for (size_t i = 0; i < s.size(); ++i) EXPECT_NEAR(s[i], want[i], 1e-12) << i;
  // All frames identical: time alone (a unit step per frame).
  EXPECT_EQ(select::path_coordinates(line_embeddings({5, 5, 5})), (std::vector<double>{0, 1, 2}));
  EXPECT_TRUE(select::path_coordinates(line_embeddings({})).empty());
}

TEST(SelectSequencePath, TheStreamingWalkerPlusTheFloorIsTheOfflineCoordinate) {
  // The walker gives W (steps only); W_t + floor x t is the offline coordinate.
  const auto e = line_embeddings({0, 2, 3, 7, 8});
  const auto s = select::path_coordinates(e);
  select::PathWalker walker;
  std::vector<double> walked;
  for (int64_t i = 0; i < e.n; ++i) walked.push_back(walker.add(e.row(i)));
  EXPECT_EQ(walked, (std::vector<double>{0, 2, 3, 7, 8}));
  const double floor = select::path_floor(walked.back() / double(e.n - 1));
  for (int64_t i = 0; i < e.n; ++i) EXPECT_NEAR(walked[size_t(i)] + floor * double(i), s[size_t(i)], 1e-12) << i;
}

TEST(SelectSequencePath, ExactOptimumOnRandomPaths) {
  std::mt19937 rng(test_seed());
  for (int trial = 0; trial < 200; ++trial) {
    const int64_t n = 1 + int64_t(rng() % 12);
    std::vector<double> s(size_t(n), 0.0);
    // Integer steps, zero a third of the time: ties and repeated coordinates.
    for (int64_t i = 1; i < n; ++i) s[size_t(i)] = s[size_t(i - 1)] + double(rng() % 3 ? rng() % 5 : 0);
    select::Embeddings as_points = line_embeddings(std::vector<float>(s.begin(), s.end()));
    for (int64_t k = 1; k <= n; ++k) {
      const auto r = select::kcenter_on_path(s, k);
      const std::string where = "trial " + std::to_string(trial) + " n " + std::to_string(n) + " k " + std::to_string(k);
      EXPECT_EQ(int64_t(r.indices.size()), k) << where;
      EXPECT_TRUE(distinct_ascending(r.indices, n)) << where;
      EXPECT_NEAR(r.radius, brute_force_optimum(as_points, k), 1e-9) << where;
      EXPECT_NEAR(r.radius, radius_of(as_points, r.indices), 1e-9) << where;
      double radius = 0, mean = 0;
      select::path_coverage(s, r.indices, &radius, &mean);
      EXPECT_DOUBLE_EQ(radius, r.radius);
      EXPECT_DOUBLE_EQ(mean, r.mean);
    }
  }
}

TEST(SelectSequencePath, EvenSpacingGivesTheMiddleFrames) {
  // 12 frames one unit apart, k = 3: clusters of 4 with the centre inside each, radius 2
  // (uniform's endpoints-included spacing would need radius 2.5 on the same frames).
  std::vector<double> s(12);
  for (size_t i = 0; i < s.size(); ++i) s[i] = double(i);
  const auto r = select::kcenter_on_path(s, 3);
  EXPECT_DOUBLE_EQ(r.radius, 2.0);
  EXPECT_EQ(r.indices.size(), 3u);
  EXPECT_DOUBLE_EQ(r.path_length, 11.0);
}

TEST(SelectSequencePath, RejectsBadInput) {
  const std::vector<double> s{0, 1, 2};
  EXPECT_THROW(select::kcenter_on_path(s, 0), Error);
  EXPECT_THROW(select::kcenter_on_path(s, 4), Error);
  EXPECT_THROW(select::kcenter_on_path(std::vector<double>{0, 2, 1}, 2), Error);
  EXPECT_THROW(select::path_coverage(s, {}, nullptr, nullptr), Error);
}

}  // namespace
}  // namespace vge::test

// Online k-center (doubling): bounded memory, exactly min(k, n) distinct frames, its
// certified bounds hold (radius <= bound, lower bound <= optimum, radius <= 8 x optimum).
#include <gtest/gtest.h>

#include "select/kcenter.h"
#include "select/online_kcenter.h"
#include "select_test_util.h"
#include "support/gpu_fixture.h"
#include "vggt_edge/error.h"

namespace vge::test {
namespace {

select::OnlineKCenter::Result run_stream(const select::Embeddings& e, int64_t k, int64_t* max_held = nullptr) {
  select::OnlineKCenter online(k, e.dim);
  int64_t held = 0;
  for (int64_t i = 0; i < e.n; ++i) {
    EXPECT_EQ(online.add(e.row(i)), i);
    held = std::max(held, online.embeddings_held());
  }
  if (max_held) *max_held = held;
  return online.finish();
}

TEST(SelectOnlineKCenter, BoundsHoldAgainstBruteForce) {
  const uint32_t seed = test_seed();
  for (int trial = 0; trial < 40; ++trial) {
    const auto e = trial % 4 ? random_embeddings(10, 2, seed + trial) : integer_embeddings(11, 2, 4, seed + trial);
    for (int64_t k = 1; k <= 3; ++k) {
      const auto r = run_stream(e, k);
      const double radius = radius_of(e, r.indices), opt = brute_force_optimum(e, k);
      EXPECT_LE(radius, r.radius_bound + 1e-9) << "trial " << trial << " k " << k;
      EXPECT_LE(r.lower_bound, opt + 1e-9) << "trial " << trial << " k " << k;
      EXPECT_LE(radius, 8 * opt + 1e-9) << "trial " << trial << " k " << k;
      EXPECT_LE(r.radius_bound, 8 * opt + 1e-9) << "trial " << trial << " k " << k;
      EXPECT_EQ(int64_t(r.indices.size()), k);
      EXPECT_TRUE(distinct_ascending(r.indices, e.n));
      EXPECT_LE(r.kept, k);
    }
  }
}

TEST(SelectOnlineKCenter, BoundedMemoryOnALongStream) {
  const auto e = random_embeddings(3000, 16, test_seed());
  int64_t held = 0;
  const auto r = run_stream(e, 20, &held);
  EXPECT_LE(held, 2 * 20 + 1);
  EXPECT_EQ(r.peak_held, held) << "the reported peak is the real one";
  EXPECT_EQ(r.indices.size(), 20u);
  EXPECT_TRUE(distinct_ascending(r.indices, e.n));
  EXPECT_GT(r.merges, 0);
  const double radius = radius_of(e, r.indices), offline = select::farthest_first_cpu(e, 0, 20).radius;
  EXPECT_LE(radius, r.radius_bound + 1e-9);
  // The online radius is <= 8 OPT and offline farthest-first >= OPT (and <= 2 OPT).
  EXPECT_LE(radius, 8 * offline + 1e-9) << "online " << radius << " offline " << offline;
  EXPECT_LE(r.lower_bound, offline + 1e-9);
}

TEST(SelectOnlineKCenter, DuplicatesAndShortStreams) {
  select::Embeddings same;
  same.n = 9;
  same.dim = 2;
  same.data.assign(18, 3.f);
  const auto r = run_stream(same, 4);
  EXPECT_EQ(r.indices, (std::vector<int64_t>{0, 1, 2, 3})) << "k distinct frames although all coincide";
  EXPECT_EQ(r.radius_bound, 0.0);
  // Fewer frames than k: all of them.
  const auto few = random_embeddings(3, 4, 7);
  EXPECT_EQ(run_stream(few, 10).indices, (std::vector<int64_t>{0, 1, 2}));
}

TEST(SelectOnlineKCenter, RejectsBadInput) {
  EXPECT_THROW(select::OnlineKCenter(0, 3), Error);
  select::OnlineKCenter o(2, 3);
  const float x[2] = {1, 2};
  EXPECT_THROW(o.add(std::span<const float>(x, 2)), Error);
}

}  // namespace
}  // namespace vge::test

// Online k-center (doubling): bounded memory, exactly min(k, n) distinct frames, its
// certified bounds hold (radius <= bound, lower bound <= optimum, bound <= 4g^2/(g-1) x
// optimum), it keeps ceil(k/2) centres where distances saturate, and on a sequence's path
// coordinate it stays within 1.25x of the exact offline k-center.
#include <gtest/gtest.h>

#include <random>

#include "select/kcenter.h"
#include "select/online_kcenter.h"
#include "select/sequence_path.h"
#include "select_test_util.h"
#include "support/gpu_fixture.h"
#include "vggt_edge/error.h"

namespace vge::test {
namespace {

select::OnlineKCenter::Result run_stream(const select::Embeddings& e, int64_t k, int64_t* max_held = nullptr,
                                         double growth = select::OnlineKCenter::kDefaultGrowth) {
  select::OnlineKCenter online(k, e.dim, growth);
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
  for (int trial = 0; trial < 60; ++trial) {
    const auto e = trial % 4 ? random_embeddings(10, 2, seed + trial) : integer_embeddings(11, 2, 4, seed + trial);
    const double growth = trial % 3 == 0 ? 2.0 : trial % 3 == 1 ? 1.5 : 1.1;
    for (int64_t k = 1; k <= 4; ++k) {
      const auto r = run_stream(e, k, nullptr, growth);
      const std::string where = "trial " + std::to_string(trial) + " k " + std::to_string(k);
      const double radius = radius_of(e, r.indices), opt = brute_force_optimum(e, k);
      EXPECT_DOUBLE_EQ(r.worst_case_ratio, 4 * growth * growth / (growth - 1));
      EXPECT_LE(radius, r.radius_bound + 1e-9) << where;
      EXPECT_LE(r.lower_bound, opt + 1e-9) << where;
      EXPECT_LE(r.radius_bound, r.worst_case_ratio * opt + 1e-9) << where;
      EXPECT_EQ(int64_t(r.indices.size()), k);
      EXPECT_TRUE(distinct_ascending(r.indices, e.n));
      EXPECT_LE(r.kept, k);
      EXPECT_LE(r.core, r.kept);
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
  // The online bound is <= 18 OPT and offline farthest-first >= OPT (and <= 2 OPT).
  EXPECT_LE(r.radius_bound, r.worst_case_ratio * offline + 1e-9) << "online " << radius << " offline " << offline;
  EXPECT_LE(r.lower_bound, offline + 1e-9);
}

// Saturated distances, the case that broke the classic doubling (one centre kept): frames
// that are all equally far apart (one-hot rows). After any thinning ceil(k/2) centres stay.
TEST(SelectOnlineKCenter, KeepsHalfOfKWhenDistancesSaturate) {
  select::Embeddings e;
  e.n = 60;
  e.dim = 60;
  e.data.assign(size_t(e.n * e.dim), 0.f);
  for (int64_t i = 0; i < e.n; ++i) e.data[size_t(i * e.dim + i)] = 1.f;
  for (int64_t k : {2, 5, 10, 15}) {
    const auto r = run_stream(e, k);
    EXPECT_GT(r.merges, 0);
    EXPECT_GE(r.kept, (k + 1) / 2) << "k " << k;
    EXPECT_EQ(int64_t(r.indices.size()), k);
  }
}

// A camera sequence's path coordinate (select/sequence_path.h): one value per frame, non-
// decreasing, with bursts of motion and still stretches. Streamed through the online path
// sketch it stays within 1.25x of the exact offline k-center on the same coordinate.
TEST(SelectOnlineKCenter, OnAPathWithinAQuarterOfTheExactOffline) {
  std::mt19937 rng(test_seed());
  std::uniform_real_distribution<double> step(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const int64_t n = 60 + trial * 37;
    std::vector<double> walked(size_t(n), 0.0), s(size_t(n), 0.0);
    for (int64_t i = 1; i < n; ++i) {
      const bool burst = (i / 25) % 3 == 1;  // every third stretch of 25 frames moves 5x faster
      const bool still = (i / 40) % 4 == 3;  // and some stretches do not move at all
      walked[size_t(i)] = walked[size_t(i - 1)] + (still ? 0.0 : (burst ? 5.0 : 1.0) * step(rng));
    }
    const double floor = select::path_floor(walked.back() / double(n - 1));
    for (int64_t i = 0; i < n; ++i) s[size_t(i)] = walked[size_t(i)] + floor * double(i);
    for (int64_t k : {5, 10, 15, 20, 30}) {
      select::OnlinePathKCenter online(k);
      for (double w : walked) online.add(w);
      EXPECT_LE(online.held(), select::OnlinePathKCenter::kSketchPerCentre * k);
      const auto chosen = online.finish();
      EXPECT_EQ(int64_t(chosen.size()), k);
      EXPECT_TRUE(distinct_ascending(chosen, n));
      double radius = 0, offline = 0;
      select::path_coverage(s, chosen, &radius, nullptr);
      select::path_coverage(s, select::kcenter_on_path(s, k).indices, &offline, nullptr);
      EXPECT_LE(radius, 1.25 * offline + 1e-9) << "trial " << trial << " n " << n << " k " << k;
    }
  }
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
  EXPECT_THROW(select::OnlineKCenter(2, 3, 1.0), Error) << "a growth factor of 1 never grows r";
  select::OnlineKCenter o(2, 3);
  const float x[2] = {1, 2};
  EXPECT_THROW(o.add(std::span<const float>(x, 2)), Error);
}

}  // namespace
}  // namespace vge::test
